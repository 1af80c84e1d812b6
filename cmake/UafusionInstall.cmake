# cmake --install: the CLI, the libraries as the package `uafusion` (find_package(uafusion) gives
# uafusion::core, uafusion::torch when built, and uafusion::<layer>), their headers, the shipped
# model and sigma correction (share/uafusion/models, where the CLI and the Python module look),
# and a Debian package of all of it (cpack -G DEB).
include(CMakePackageConfigHelpers)

install(TARGETS uafusion RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(f uafusion_default.pt geometric_sigma.json)
  if(EXISTS ${PROJECT_SOURCE_DIR}/models/${f})
    install(FILES ${PROJECT_SOURCE_DIR}/models/${f} DESTINATION ${CMAKE_INSTALL_DATADIR}/uafusion/models)
  endif()
endforeach()

set(config_dir ${CMAKE_INSTALL_LIBDIR}/cmake/uafusion)
install(EXPORT uafusionTargets NAMESPACE uafusion:: DESTINATION ${config_dir})
configure_package_config_file(cmake/uafusionConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/uafusionConfig.cmake
                              INSTALL_DESTINATION ${config_dir})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/uafusionConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/uafusionConfig.cmake
              ${PROJECT_BINARY_DIR}/uafusionConfigVersion.cmake DESTINATION ${config_dir})

# The Debian package: its dependencies come from dpkg-shlibdeps on what it installs.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME uafusion)
set(CPACK_PACKAGE_CONTACT "uafusion developers <uafusion@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "Relative camera pose with an honest uncertainty (UA-Fusion): CLI, libraries, Python module")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
# The headers and static libraries are for find_package(uafusion): a C++ user also needs the -dev
# packages their targets link (scripts/install-deps.sh has them all).
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "libopencv-dev, libceres-dev, libeigen3-dev, nlohmann-json3-dev, \
libfmt-dev, libzip-dev, zlib1g-dev, libturbojpeg0-dev, libhdf5-dev, libwebp-dev, liblz4-dev, libssl-dev, libtorch-dev")
if(UAFUSION_PYTHON)
  set(CPACK_DEBIAN_PACKAGE_DEPENDS "python3-numpy")  # the module imports it; no shared library
endif()
include(CPack)
