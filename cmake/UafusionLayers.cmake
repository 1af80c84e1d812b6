# One CMake library per layer of src/uafusion/, linked only to the layers below it.
#
# Each layer sees the headers of its own folder and of the layers it links, and no others: its
# include root is a folder of its own in the build tree, build/layers/NAME, holding one link
# uafusion/NAME -> src/uafusion/NAME. Include roots travel with PUBLIC links, so an upward
# #include "uafusion/pipeline/..." from, say, geometry/ fails to compile ("No such file or
# directory") instead of building a hidden cycle.

# uafusion_add_layer(NAME DEPS layer... [PUBLIC_LIBS ...] [PRIVATE_LIBS ...])
# builds src/uafusion/NAME/*.cc into uafusion_NAME, with the ALIAS uafusion::NAME.
function(uafusion_add_layer name)
  cmake_parse_arguments(L "" "" "DEPS;PUBLIC_LIBS;PRIVATE_LIBS" ${ARGN})
  set(stage ${PROJECT_BINARY_DIR}/layers/${name})
  file(MAKE_DIRECTORY ${stage}/uafusion)
  if(NOT EXISTS ${stage}/uafusion/${name})
    file(CREATE_LINK ${PROJECT_SOURCE_DIR}/src/uafusion/${name} ${stage}/uafusion/${name} SYMBOLIC)
  endif()
  file(GLOB sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/uafusion/${name}/*.cc)
  add_library(uafusion_${name} STATIC ${sources})
  add_library(uafusion::${name} ALIAS uafusion_${name})
  target_include_directories(uafusion_${name} PUBLIC $<BUILD_INTERFACE:${stage}>
                                                    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_options(uafusion_${name} PRIVATE ${UAFUSION_WARNINGS})
  set(deps "")
  foreach(d IN LISTS L_DEPS)
    list(APPEND deps uafusion_${d})
  endforeach()
  target_link_libraries(uafusion_${name} PUBLIC ${deps} ${L_PUBLIC_LIBS} PRIVATE ${L_PRIVATE_LIBS})
  # Installed as uafusion::NAME (find_package(uafusion)), with its headers under
  # include/uafusion/NAME.
  set_target_properties(uafusion_${name} PROPERTIES EXPORT_NAME ${name})
  install(TARGETS uafusion_${name} EXPORT uafusionTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/src/uafusion/${name}/
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/uafusion/${name} FILES_MATCHING PATTERN "*.h")
endfunction()

# uafusion_add_group(NAME layer...): an INTERFACE target uafusion_NAME (ALIAS uafusion::NAME) that
# links the given layers, for consumers that want a whole half of the library.
function(uafusion_add_group name)
  add_library(uafusion_${name} INTERFACE)
  add_library(uafusion::${name} ALIAS uafusion_${name})
  foreach(d IN LISTS ARGN)
    target_link_libraries(uafusion_${name} INTERFACE uafusion_${d})
  endforeach()
  set_target_properties(uafusion_${name} PROPERTIES EXPORT_NAME ${name})
  install(TARGETS uafusion_${name} EXPORT uafusionTargets)
endfunction()
