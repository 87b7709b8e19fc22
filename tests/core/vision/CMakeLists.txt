omni_add_test(render_test SOURCES render_test.cpp LINK omni::sim)
