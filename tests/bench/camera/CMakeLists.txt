omni_add_bench(camera
  SOURCES camera_bench.cpp
  LINK omni::drivers_camera omni::emulators omni::session omni::tracking omni::sim omni::io
       nlohmann_json::nlohmann_json)
if(TARGET bench_camera)
  target_compile_definitions(bench_camera PRIVATE
    OMNI_CLI_PATH="$<TARGET_FILE:omnimeter>" OMNI_HOST_PATH="$<TARGET_FILE:capi_rig_host>")
  add_dependencies(bench_camera omnimeter capi_rig_host)
endif()
