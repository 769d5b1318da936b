#pragma once
// The per-view chain of the whole method in one process (what `kinect3d reconstruct` runs): green-screen
// segmentation (3.2.1) -> depth denoising (ch. 4) -> depth super-resolution (ch. 5) -> incremental
// pairwise registration (3.2.2) -> global alignment of the loop (3.2.3, align()). The nodes run the same stage
// libraries one per process; this class only sequences them and keeps per-stage timings, so both give the same model
// for the same options.
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "kinect3d_capture/green_screen_segmenter.h"
#include "kinect3d_capture/rgbd_frame.h"
#include "kinect3d_denoise/depth_denoiser.h"
#include "kinect3d_denoise/depth_super_resolution.h"
#include "kinect3d_registration/global_alignment.h"
#include "kinect3d_registration/incremental_registration.h"

namespace kinect3d {

enum class SegmentationMode {
  kAuto,  ///< Segment views that carry no mask; keep the masks that came with the data.
  kOn,    ///< Always segment (replacing any mask).
  kOff,   ///< Never segment: use the data's mask if any, else the whole image.
};
/// "auto", "on", "off"; throws InputError naming the value.
SegmentationMode parseSegmentationMode(const std::string& name);

/// Which image of each view the pipeline keeps for the model (ViewOutcome::frame), cropped to the object.
enum class KeptFrame {
  kNone,        ///< Keep none (the model is fused from the registration clouds).
  kDenoised,    ///< The view after segmentation and denoising, before super-resolution.
  kRegistered,  ///< The view registration saw (super-resolved when super-resolution is on).
};
/// "none", "denoised", "registered"; throws InputError naming the value.
KeptFrame parseKeptFrame(const std::string& name);

struct ReconstructionPipelineParameters {
  SegmentationMode segmentation = SegmentationMode::kAuto;
  GreenScreenSegmenter::Parameters segmenter;
  DepthDenoiserParams denoiser;  ///< method kNone skips the stage
  /// superres.factor 1 skips the stage (the default here: the thesis' baseline), 2 or 4 upsample.
  DepthSuperResolutionParams superres = [] {
    DepthSuperResolutionParams p;
    p.factor = 1;
    return p;
  }();
  IncrementalRegistrationParameters registration;
  GlobalAlignmentParameters alignment;
  /// The image kept per view for fusion and colour (ViewOutcome::frame).
  KeptFrame kept_frame = KeptFrame::kRegistered;
  /// Pixels of margin around the object's bounding box when cropping the kept frame.
  int kept_frame_margin = 4;
};

/// What happened to one view.
struct ViewOutcome {
  uint32_t view_id = 0;
  bool registered = false;  ///< Merged into the model.
  std::string status;       ///< "ok", or what failed (segmentation, registration).
  RegisteredViewResult registration;
  /// View -> object after global alignment (align()); the pairwise pose until then.
  Eigen::Matrix4d pose = Eigen::Matrix4d::Identity();
  /// After align(): what `pose` is (a view that failed pairwise may be recovered or placed by a known
  /// turntable step); until then kRegistered when registered, kFailed otherwise.
  ViewPoseStatus pose_status = ViewPoseStatus::kFailed;
  std::string pose_message;  ///< Why the view is not kRegistered, after align().
  /// The view goes into the model: registered, recovered, or placed by a known step.
  bool inModel() const {
    return pose_status == ViewPoseStatus::kRegistered || pose_status == ViewPoseStatus::kRecovered ||
           pose_status == ViewPoseStatus::kFromStep;
  }
  std::map<std::string, double> milliseconds;  ///< per stage
  /// The processed view kept for fusion and colour (ReconstructionPipelineParameters::kept_frame), cropped
  /// to the object's bounding box (mask and valid depth) with the intrinsics shifted; null when none is kept.
  std::shared_ptr<const RGBDFrame> frame;
};

/// A view after the stages before registration (segmentation, denoising, super-resolution): what
/// ReconstructionPipeline::prepare() makes and addPrepared() registers.
struct PreparedView {
  RGBDFrame frame;      ///< The view registration will see.
  ViewOutcome outcome;  ///< View id, the stages' milliseconds, the kept frame; or why the view failed.
  bool failed = false;  ///< A stage failed (outcome.status says which): the view is not registered.
};

/// `frame` cropped to the bounding box of its object pixels (mask, or valid depth without a mask) grown by
/// `margin` pixels, images deep-copied and the principal point shifted so every pixel keeps its ray. An
/// empty object gives an empty (0 x 0) frame.
RGBDFrame cropToObject(const RGBDFrame& frame, int margin);

class ReconstructionPipeline {
 public:
  explicit ReconstructionPipeline(const ReconstructionPipelineParameters& parameters);
  const ReconstructionPipelineParameters& parameters() const { return parameters_; }

  /// Runs one view through every stage. Never throws for a bad view: the failure is reported in
  /// `outcome` (the view is kept out of the model) and the scan goes on.
  void addView(const RGBDFrame& frame, ViewOutcome& outcome);

  /// The stages of addView() before registration. They keep no state from view to view, so the next
  /// view's prepare() may run on another thread while addPrepared() registers this one (one prepare() at a
  /// time: the stages reuse scratch buffers). Never throws for a bad view.
  void prepare(const RGBDFrame& frame, PreparedView& prepared) const;
  /// Registers a prepared view (in scan order) and records its outcome; addView = prepare + addPrepared.
  void addPrepared(PreparedView&& prepared, ViewOutcome& outcome);

  /// addView() on every frame `next` gives, on both cores: `preparers` threads read and prepare the next
  /// views (at most `ahead` read and not yet registered, at least one per thread) while this one registers
  /// them in scan order. Preparing (reading, segmentation, denoising: ~65 ms a view at 640x480) costs more
  /// than registering (~45 ms), so one preparing thread kept the registering one waiting; with two, the three
  /// threads share the two cores. The outcomes are the same, in the same order, as addView() one by one,
  /// whatever the threads' timing. `next(frame)` fills the next frame, false at the end; it runs on a
  /// preparing thread, one call at a time (under a lock). `done(outcome)` runs on the calling thread after
  /// each view's registration. An exception from `next` (or a stage) stops the reading, the views read before
  /// it are still registered, and it is rethrown; one from `done` stops every thread and is rethrown.
  void addViews(const std::function<bool(RGBDFrame&)>& next, const std::function<void(const ViewOutcome&)>& done,
                size_t ahead = 3, int preparers = 2);

  /// Global alignment (3.2.3) of the views added so far: detects the loop closure, corrects the poses
  /// of outcomes() (ViewOutcome::pose) and returns what it did; poses stay pairwise when it cannot.
  void align(GlobalAlignmentResult& result);

  const IncrementalRegistration& registration() const { return registration_; }
  const std::vector<ViewOutcome>& outcomes() const { return outcomes_; }

 private:
  /// prepare() with the given stages (a preparing thread's own copies).
  void prepareWith(const GreenScreenSegmenter& segmenter, const DepthDenoiser& denoiser,
                   const DepthSuperResolution& superres, const RGBDFrame& frame, PreparedView& prepared) const;

  ReconstructionPipelineParameters parameters_;
  GreenScreenSegmenter segmenter_;
  DepthDenoiser denoiser_;
  DepthSuperResolution superres_;
  IncrementalRegistration registration_;
  std::vector<ViewOutcome> outcomes_;
  /// The SIFT features of each registered view (for the SIFT pairs of the loop edge), by outcome.
  std::vector<std::shared_ptr<const SiftFeatures>> features_;
};

}  // namespace kinect3d
