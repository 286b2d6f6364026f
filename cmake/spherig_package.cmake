# The CMake package (docs/api.md "Using the installed package"): `cmake --install` puts the
# headers, the static libraries and spherigConfig.cmake under the prefix, so that an outside
# project does find_package(spherig) and links
#   spherig::spherig   the runtime: rig files, RigInstance, crowds, fitting core (no tinygltf)
#   spherig::skinning  glTF loading, clips, fitting a character (COMPONENTS skinning; tinygltf)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

add_library(spherig_spherig INTERFACE)
target_link_libraries(spherig_spherig INTERFACE spherig_runtime spherig_core)
set_target_properties(spherig_spherig PROPERTIES EXPORT_NAME spherig)
set_target_properties(spherig_core PROPERTIES EXPORT_NAME core)
set_target_properties(spherig_runtime PROPERTIES EXPORT_NAME runtime)
set_target_properties(spherig_skinning PROPERTIES EXPORT_NAME skinning)
# The same names inside this build, so examples link exactly what a consumer links.
add_library(spherig::spherig ALIAS spherig_spherig)
add_library(spherig::core ALIAS spherig_core)
add_library(spherig::runtime ALIAS spherig_runtime)
add_library(spherig::skinning ALIAS spherig_skinning)

set(_spherig_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/spherig)
install(TARGETS spherig_core spherig_runtime spherig_spherig EXPORT spherigTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS spherig_skinning EXPORT spherigSkinningTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/lib/include/spherig ${PROJECT_SOURCE_DIR}/skinning/include/spherig
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT spherigTargets NAMESPACE spherig:: DESTINATION ${_spherig_cmake_dir})
install(EXPORT spherigSkinningTargets NAMESPACE spherig:: DESTINATION ${_spherig_cmake_dir})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/spherigConfig.cmake.in
  ${PROJECT_BINARY_DIR}/spherigConfig.cmake INSTALL_DESTINATION ${_spherig_cmake_dir})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/spherigConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/spherigConfig.cmake ${PROJECT_BINARY_DIR}/spherigConfigVersion.cmake
        DESTINATION ${_spherig_cmake_dir})
