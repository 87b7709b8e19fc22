omni_add_test(geometry_test
  SOURCES rigid_test.cpp axis_line_test.cpp
  LINK omni::geometry)
