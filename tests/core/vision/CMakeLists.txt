omni_add_test(render_test SOURCES render_test.cpp LINK omni::sim)
omni_add_test(dot_detect_test SOURCES dot_detect_test.cpp LINK omni::vision omni::sim)
omni_add_test(dot_track_test SOURCES dot_track_test.cpp LINK omni::vision omni::sim)
omni_add_test(vision_files_test SOURCES files_test.cpp LINK omni::vision omni::io)
