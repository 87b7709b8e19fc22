# libomnimeter_plugin.so: the C ABI (plugin/include/omnimeter/omnimeter.h) over omni_session.
# Only the omnimeter_* symbols are exported: hidden visibility, an explicit export macro, and a
# version script that makes everything else local (the static omni libraries included).
add_library(omnimeter_plugin SHARED omnimeter_capi.cpp)
target_include_directories(omnimeter_plugin
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/../include>
         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(omnimeter_plugin PRIVATE omni::session)
target_compile_definitions(omnimeter_plugin PRIVATE OMNI_VERSION_STRING="${PROJECT_VERSION}")
set_target_properties(omnimeter_plugin PROPERTIES
  C_VISIBILITY_PRESET hidden CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  VERSION ${PROJECT_VERSION} SOVERSION 1
  LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/omnimeter_plugin.map)
target_link_options(omnimeter_plugin PRIVATE
  -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/omnimeter_plugin.map -Wl,--exclude-libs,ALL
  -Wl,--no-undefined)
omni_target_options(omnimeter_plugin)
install(TARGETS omnimeter_plugin LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES ${CMAKE_CURRENT_SOURCE_DIR}/../include/omnimeter/omnimeter.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/omnimeter)
