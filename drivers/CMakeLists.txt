# Stage drivers, transports, emulators and camera sources (issue 5, docs/drivers.md).
#
# Layers (STYLE.md habit 11), one library per folder, arrows pointing down only:
#   omni_drivers_stage      stage/      the Stage interface and its value types (common only)
#   omni_drivers_transport  transport/  serial, TCP, in-process fake, pty helper (common only)
#   omni_drivers_protocol   protocol/   PTU ASCII and Pelco-D encode/decode, no I/O (common only)
#   omni_drivers_sim        sim/        the simulated stage (the one arrow into core: kinematics)
#   omni_drivers            devices/    PTU and Pelco-D stages over a transport, open_stage(uri)
#   omni_emulators          emulators/  PTU and Pelco-D device emulators on a pty or TCP port
#   omni_drivers_camera     camera/     camera sources (simulated, V4L2, recorded)
foreach(part stage transport protocol sim devices emulators camera)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
