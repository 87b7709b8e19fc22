omni_add_library(common PUBLIC_LINK Eigen3::Eigen)
