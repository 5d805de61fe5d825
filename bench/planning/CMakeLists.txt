# thrower.cpp (Eigen only) generates configs/throw-3d.yaml's throws for Throw3DConfigFacing.
imacatch_add_bench(bench_planning SOURCES bench_planning.cpp ${PROJECT_SOURCE_DIR}/src/experiment/thrower.cpp DEPS imacatch_planning)
