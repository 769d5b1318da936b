# A view a stage did not pass on (published on scan/rejected by segmentation, denoise, superres and
# pairwise_registration): bad encodings or sizes, no valid depth, a library failure, or a user's choice
# such as segmentation's on_failure drop. The stages downstream stop waiting for it.

# The view's header (stamp of the frame it was taken from).
std_msgs/Header header
# Index of the view in the scan.
uint32 view_id
# The node that did not pass it on.
string node
# Why, as the node logged it.
string reason
