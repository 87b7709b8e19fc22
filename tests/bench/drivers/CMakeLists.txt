omni_add_bench(drivers
  SOURCES drivers_bench.cpp
  LINK omni::drivers omni::emulators omni::io nlohmann_json::nlohmann_json)
