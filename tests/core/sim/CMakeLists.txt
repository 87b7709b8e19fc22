omni_add_test(sim_rig_test SOURCES rig_test.cpp LINK omni::sim TIMEOUT 60)
omni_add_test(sim_plan_test SOURCES experiment_plan_test.cpp LINK omni::sim TIMEOUT 60)
omni_add_test(sim_run_test SOURCES experiments_test.cpp LINK omni::sim TIMEOUT 120)
omni_add_test(sim_vision_test SOURCES sim_vision_test.cpp LINK omni::sim TIMEOUT 120)
