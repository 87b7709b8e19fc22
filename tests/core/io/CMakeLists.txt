omni_add_test(io_sequence_test SOURCES sequence_test.cpp LINK omni::io TIMEOUT 60)
