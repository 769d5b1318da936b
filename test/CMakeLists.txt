# Node-graph tests (rostest); each .test file starts the nodes it checks and a gtest or script checker.
