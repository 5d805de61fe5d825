imacatch_add_bench(bench_qp SOURCES bench_qp.cpp DEPS imacatch_qp)
