omni_add_test(common_test SOURCES error_test.cpp LINK omni::common)
