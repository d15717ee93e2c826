# One library per layer of docs/architecture.md; dependencies point down only.
cathnav_layer(cathnav_model   model   Eigen3::Eigen Boost::boost)
cathnav_layer(cathnav_control control cathnav_model)
# Anatomy meshes and point-based registration (issue 8): geometry over model, files via assimp.
cathnav_layer(cathnav_anatomy anatomy cathnav_model assimp::assimp)
cathnav_layer(cathnav_config  config  cathnav_control PkgConfig::TOMLPP)
cathnav_layer(cathnav_sim     sim     cathnav_model cathnav_anatomy cathnav_config Threads::Threads)
cathnav_layer(cathnav_devices devices cathnav_model cathnav_config Threads::Threads)
cathnav_layer(cathnav_session session cathnav_control cathnav_config SQLite::SQLite3)
cathnav_layer(cathnav_app     app     cathnav_devices cathnav_session cathnav_sim cathnav_control Threads::Threads)
# Beside app (it serves app's buffers to the network), below ui.
cathnav_layer(cathnav_igtl    igtl    cathnav_app OpenIGTLink::OpenIGTLink Threads::Threads)

# The SpaceNavigator through libspnav (Debian's libspnav-dev) when it is installed; without it
# the 3D input is the simulator's only and openSpaceNavigator() says what to install.
pkg_check_modules(SPNAV IMPORTED_TARGET spnav)
if(SPNAV_FOUND)
  target_link_libraries(cathnav_devices PRIVATE PkgConfig::SPNAV)
  target_compile_definitions(cathnav_devices PRIVATE CATHNAV_HAVE_SPNAV)
  message(STATUS "SpaceNavigator input: libspnav ${SPNAV_VERSION}")
else()
  message(STATUS "SpaceNavigator input: off (libspnav-dev not installed)")
endif()

# The Novint Falcon through libftdi1 (Debian's libftdi1-dev) when it is installed.
pkg_check_modules(FTDI1 IMPORTED_TARGET libftdi1)
if(FTDI1_FOUND)
  target_link_libraries(cathnav_devices PRIVATE PkgConfig::FTDI1)
  target_compile_definitions(cathnav_devices PRIVATE CATHNAV_HAVE_FTDI)
  message(STATUS "Novint Falcon input: libftdi1 ${FTDI1_VERSION}")
else()
  message(STATUS "Novint Falcon input: off (libftdi1-dev not installed)")
endif()

file(GLOB _cli_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(cathnav-cli ${_cli_srcs})
target_link_libraries(cathnav-cli PRIVATE cathnav_app cathnav_igtl cathnav_warnings)
cathnav_pch(cathnav-cli ${CATHNAV_PCH_CORE})

file(GLOB _sim_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/simlab/*.cpp)
if(_sim_srcs)
  add_executable(cathnav-sim ${_sim_srcs})
  target_link_libraries(cathnav-sim PRIVATE cathnav_sim cathnav_warnings)
endif()

# Where the shipped defaults live; CATHNAV_CONFIG_DIR in the environment overrides it.
target_compile_definitions(cathnav_config PRIVATE CATHNAV_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
