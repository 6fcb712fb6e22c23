cmake_minimum_required(VERSION 3.10)
project(continuum_avoidance)

# ---------------------------------------------------------------------------------------------------------------
# Options
#   CA_CORE_ONLY   build only the ROS-free core, its tests, the benchmarks and cr_cli, without catkin (plain CMake)
#   CA_SANITIZE    build everything with AddressSanitizer + UndefinedBehaviorSanitizer
#   CA_BENCHMARKS  build the Google Benchmark targets in bench/ (needs libbenchmark-dev)
# ---------------------------------------------------------------------------------------------------------------
option(CA_CORE_ONLY "Build only the ROS-free core (no catkin)" OFF)
option(CA_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(CA_BENCHMARKS "Build the benchmarks in bench/" ON)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# No -march=native: Debian's FCL (a test/benchmark dependency) is built for the generic ABI and an Eigen alignment
# mismatch gives wrong FCL distances. EIGEN_MAX_ALIGN_BYTES=16 keeps every target on the same Eigen ABI.
add_compile_options(-Wall -Wextra)
add_compile_definitions(EIGEN_MAX_ALIGN_BYTES=16)
if(CA_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CCD REQUIRED IMPORTED_TARGET ccd)
pkg_check_modules(NLOPT REQUIRED IMPORTED_TARGET nlopt)
pkg_check_modules(YAMLCPP REQUIRED IMPORTED_TARGET yaml-cpp)

# ---------------------------------------------------------------------------------------------------------------
# catkin (skipped with CA_CORE_ONLY)
# ---------------------------------------------------------------------------------------------------------------
set(CA_ROS_COMPONENTS roscpp std_msgs geometry_msgs sensor_msgs visualization_msgs diagnostic_msgs tf2 tf2_ros
    tf2_geometry_msgs diagnostic_updater interactive_markers urdf rosbag std_srvs message_generation)
file(GLOB CA_MSG_FILES RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/msg ${CMAKE_CURRENT_SOURCE_DIR}/msg/*.msg)
file(GLOB CA_SRV_FILES RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/srv ${CMAKE_CURRENT_SOURCE_DIR}/srv/*.srv)
if(NOT CA_CORE_ONLY)
  find_package(catkin REQUIRED COMPONENTS ${CA_ROS_COMPONENTS})
  if(CA_MSG_FILES)
    add_message_files(FILES ${CA_MSG_FILES})
  endif()
  if(CA_SRV_FILES)
    add_service_files(FILES ${CA_SRV_FILES})
  endif()
  if(CA_MSG_FILES OR CA_SRV_FILES)
    generate_messages(DEPENDENCIES std_msgs geometry_msgs sensor_msgs)
  endif()
  catkin_package(
    INCLUDE_DIRS include
    LIBRARIES continuum_avoidance_core
    CATKIN_DEPENDS roscpp std_msgs geometry_msgs sensor_msgs visualization_msgs diagnostic_msgs tf2 tf2_ros
                   tf2_geometry_msgs diagnostic_updater interactive_markers urdf rosbag std_srvs message_runtime
    DEPENDS EIGEN3)
endif()

# ---------------------------------------------------------------------------------------------------------------
# The ROS-free core. It gets no catkin include directories; because Debian installs ROS under /usr (a default
# include path), the check below also fails the build if a core file mentions a ROS header or ros::.
# ---------------------------------------------------------------------------------------------------------------
file(GLOB CA_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/core/*.cpp)
add_custom_target(continuum_avoidance_core_ros_free_check
  COMMAND ${CMAKE_COMMAND} "-DDIRS=${CMAKE_CURRENT_SOURCE_DIR}/include/continuum_avoidance/core|${CMAKE_CURRENT_SOURCE_DIR}/src/core"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/check_ros_free.cmake
  COMMENT "Checking that the core library includes no ROS header"
  VERBATIM)
add_library(continuum_avoidance_core ${CA_CORE_SOURCES})
add_dependencies(continuum_avoidance_core continuum_avoidance_core_ros_free_check)
set_target_properties(continuum_avoidance_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(continuum_avoidance_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> ${EIGEN3_INCLUDE_DIR})
target_link_libraries(continuum_avoidance_core PUBLIC PkgConfig::CCD PkgConfig::NLOPT PkgConfig::YAMLCPP util)
target_compile_definitions(continuum_avoidance_core PUBLIC
  CA_PACKAGE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

# ---------------------------------------------------------------------------------------------------------------
# cr_cli: the offline command-line tool (one file per subcommand in src/cli/)
# ---------------------------------------------------------------------------------------------------------------
file(GLOB CA_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/cli/*.cpp)
add_executable(cr_cli ${CA_CLI_SOURCES})
target_link_libraries(cr_cli continuum_avoidance_core)
if(NOT CA_CORE_ONLY)
  set_target_properties(cr_cli PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})
endif()

# ---------------------------------------------------------------------------------------------------------------
# Tools: cr_device_sim (the motor/IMU microcontroller on a pty, no ROS) and cr_hil_bench (closed loop over a pty)
# ---------------------------------------------------------------------------------------------------------------
foreach(tool cr_device_sim cr_hil_bench)
  add_executable(${tool} ${CMAKE_CURRENT_SOURCE_DIR}/src/tools/${tool}.cpp)
  target_link_libraries(${tool} continuum_avoidance_core pthread)
  if(NOT CA_CORE_ONLY)
    set_target_properties(${tool} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})
  endif()
endforeach()

# ---------------------------------------------------------------------------------------------------------------
# Core tests: every test/core/test_*.cpp is one gtest executable linked only to the core.
# ---------------------------------------------------------------------------------------------------------------
file(GLOB CA_CORE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/core/test_*.cpp)
# FCL (libfcl-dev) is a test and benchmark dependency only: core tests whose file name contains "fcl" link it
# (an independent distance reference). Same Eigen ABI everywhere: EIGEN_MAX_ALIGN_BYTES=16, no -march=native.
find_package(fcl QUIET)
function(ca_link_fcl_if_needed target name)
  if(name MATCHES "fcl")
    if(NOT fcl_FOUND)
      message(FATAL_ERROR "${name} needs FCL (apt-get install libfcl-dev; see scripts/install_deps.sh)")
    endif()
    target_link_libraries(${target} fcl)
  endif()
endfunction()
if(CA_CORE_ONLY)
  enable_testing()
  find_package(GTest REQUIRED)
  foreach(src ${CA_CORE_TESTS})
    get_filename_component(name ${src} NAME_WE)
    add_executable(core_${name} ${src} ${CMAKE_CURRENT_SOURCE_DIR}/test/core/gtest_main.cpp)
    target_link_libraries(core_${name} continuum_avoidance_core GTest::gtest pthread)
    target_compile_definitions(core_${name} PRIVATE CR_CLI_PATH="$<TARGET_FILE:cr_cli>" CA_CMAKE_COMMAND="${CMAKE_COMMAND}"
                               CR_DEVICE_SIM_PATH="$<TARGET_FILE:cr_device_sim>")
    ca_link_fcl_if_needed(core_${name} ${name})
    add_dependencies(core_${name} cr_cli cr_device_sim)
    add_test(NAME core_${name} COMMAND core_${name} WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  endforeach()
elseif(CATKIN_ENABLE_TESTING)
  foreach(src ${CA_CORE_TESTS})
    get_filename_component(name ${src} NAME_WE)
    catkin_add_gtest(core_${name} ${src} ${CMAKE_CURRENT_SOURCE_DIR}/test/core/gtest_main.cpp
                     WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(core_${name} continuum_avoidance_core)
    target_compile_definitions(core_${name} PRIVATE CR_CLI_PATH="$<TARGET_FILE:cr_cli>" CA_CMAKE_COMMAND="${CMAKE_COMMAND}"
                               CR_DEVICE_SIM_PATH="$<TARGET_FILE:cr_device_sim>")
    ca_link_fcl_if_needed(core_${name} ${name})
    add_dependencies(core_${name} cr_cli cr_device_sim)
  endforeach()
endif()

# ---------------------------------------------------------------------------------------------------------------
# Benchmarks: every bench/bench_*.cpp is one Google Benchmark executable (not a test; see README).
# ---------------------------------------------------------------------------------------------------------------
if(CA_BENCHMARKS)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    file(GLOB CA_BENCHES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/bench_*.cpp)
    find_package(fcl QUIET)
    foreach(src ${CA_BENCHES})
      get_filename_component(name ${src} NAME_WE)
      add_executable(${name} ${src})
      target_link_libraries(${name} continuum_avoidance_core benchmark::benchmark pthread)
      if(fcl_FOUND)
        target_link_libraries(${name} fcl)
        target_compile_definitions(${name} PRIVATE CA_HAVE_FCL=1)
      endif()
      if(NOT CA_CORE_ONLY)
        set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})
      endif()
    endforeach()
  else()
    message(STATUS "libbenchmark-dev not found: benchmarks are not built")
  endif()
endif()

# ---------------------------------------------------------------------------------------------------------------
# The ROS layer and nodes (catkin only)
# ---------------------------------------------------------------------------------------------------------------
if(NOT CA_CORE_ONLY)
  include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/ros_layer.cmake OPTIONAL)
endif()
