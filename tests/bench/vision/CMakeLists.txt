omni_add_bench(vision SOURCES vision_bench.cpp LINK omni::vision omni::sim)
