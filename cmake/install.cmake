# Installation: headers, the libraries, the omniloc executable, an exported CMake package
# (find_package(omniloc CONFIG): omniloc::core, omniloc::sim, omniloc::eval,
# omniloc::calibration, omniloc::io) with its version file, and a pkg-config file. A robot
# links omniloc::core (Eigen only) and, to read YAML and CSV, omniloc::io (yaml-cpp). The vision
# (OpenCV) and experiments layers serve the CLI and are not installed as libraries.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

foreach(layer core sim eval calibration io)
  set_target_properties(omniloc_${layer} PROPERTIES EXPORT_NAME ${layer})
endforeach()

install(TARGETS omniloc_core omniloc_sim omniloc_eval omniloc_calibration omniloc_io
        EXPORT omnilocTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS omniloc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/omniloc DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

set(OMNILOC_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/omniloc)
install(EXPORT omnilocTargets NAMESPACE omniloc:: DESTINATION ${OMNILOC_CMAKE_DIR})
configure_package_config_file(cmake/omnilocConfig.cmake.in
                              ${CMAKE_CURRENT_BINARY_DIR}/omnilocConfig.cmake
                              INSTALL_DESTINATION ${OMNILOC_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/omnilocConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/omnilocConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/omnilocConfigVersion.cmake
        DESTINATION ${OMNILOC_CMAKE_DIR})

configure_file(cmake/omniloc.pc.in ${CMAKE_CURRENT_BINARY_DIR}/omniloc.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/omniloc.pc
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# `omniloc report`'s figures: the script the installed executable looks for beside itself
# (../share/omniloc, apps/omniloc/report_figures.cpp), with the stereo plots it imports.
install(FILES scripts/report_figures.py scripts/plot_stereo.py
        DESTINATION ${CMAKE_INSTALL_DATADIR}/omniloc)

# The consistency matrix scripts/consistency_matrix.py made (docs/fusion.md), which the page
# shows from share/omniloc beside an installed executable (apps/omniloc/report_figures.cpp,
# findConsistencyMatrix); OPTIONAL: without it the page says how to build it.
install(FILES docs/consistency-matrix.json DESTINATION ${CMAKE_INSTALL_DATADIR}/omniloc OPTIONAL)
