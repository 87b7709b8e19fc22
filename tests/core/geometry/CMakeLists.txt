omni_add_test(geometry_test
  SOURCES test_reseed.cpp rigid_test.cpp axis_line_test.cpp plane_fit_test.cpp circle_fit_test.cpp
  axis_fit_test.cpp robustness_test.cpp
  LINK omni::geometry)
