# The ROS layer: the continuum_avoidance_ros library (src/ros/, include/continuum_avoidance/ros/), the node
# executables (src/nodes/NAME_main.cpp), the ROS-layer gtests (test/ros/test_*.cpp) and the rostests
# (test/rostest/*.test). Included from CMakeLists.txt in catkin mode only.

# --- library -----------------------------------------------------------------------------------------------------
file(GLOB CA_ROS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/ros/*.cpp)
add_library(continuum_avoidance_ros ${CA_ROS_SOURCES})
target_include_directories(continuum_avoidance_ros PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/include ${CATKIN_DEVEL_PREFIX}/${CATKIN_GLOBAL_INCLUDE_DESTINATION} ${catkin_INCLUDE_DIRS})
target_link_libraries(continuum_avoidance_ros continuum_avoidance_core ${catkin_LIBRARIES})
add_dependencies(continuum_avoidance_ros ${${PROJECT_NAME}_EXPORTED_TARGETS} ${catkin_EXPORTED_TARGETS})

# --- nodes -----------------------------------------------------------------------------------------------------
set(CA_NODES kinematics_node robot_sim_node trajectory_publisher obstacle_publisher distance_node tracker_node
             controller_node motor_driver_node robot_sim)
foreach(node ${CA_NODES})
  add_executable(${node} ${CMAKE_CURRENT_SOURCE_DIR}/src/nodes/${node}_main.cpp)
  target_link_libraries(${node} continuum_avoidance_ros)
  set_target_properties(${node} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})
endforeach()

if(CATKIN_ENABLE_TESTING)
  # --- ROS-layer gtests (no master needed) ---------------------------------------------------------------------
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(URDFDOM REQUIRED urdfdom)
  file(GLOB CA_ROS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/ros/test_*.cpp)
  foreach(src ${CA_ROS_TESTS})
    get_filename_component(name ${src} NAME_WE)
    catkin_add_gtest(ros_${name} ${src} ${CMAKE_CURRENT_SOURCE_DIR}/test/core/gtest_main.cpp
                     WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
    target_include_directories(ros_${name} PRIVATE ${URDFDOM_INCLUDE_DIRS} ${CMAKE_CURRENT_SOURCE_DIR}/test/core)
    target_link_libraries(ros_${name} continuum_avoidance_ros ${URDFDOM_LIBRARIES})
    target_compile_definitions(ros_${name} PRIVATE CR_CLI_PATH="$<TARGET_FILE:cr_cli>")
    add_dependencies(ros_${name} cr_cli)
  endforeach()

  # --- rostests ------------------------------------------------------------------------------------------------
  find_package(rostest REQUIRED)
  set(CA_ROSTEST_DEPS ${CA_NODES} cr_cli)
  # Every shipped scenario through the ROS graph (one rostest per scenario file).
  file(GLOB CA_SCENARIOS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/config/scenarios/*.yaml)
  foreach(s ${CA_SCENARIOS})
    get_filename_component(sname ${s} NAME_WE)
    add_rostest(test/rostest/scenario.test ARGS scenario:=${sname} DEPENDENCIES ${CA_ROSTEST_DEPS})
  endforeach()
  file(GLOB CA_ROSTESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/rostest/*.test)
  foreach(t ${CA_ROSTESTS})
    get_filename_component(tname ${t} NAME)
    if(NOT tname STREQUAL "scenario.test")
      add_rostest(test/rostest/${tname} DEPENDENCIES ${CA_ROSTEST_DEPS})
    endif()
  endforeach()
  # Every launch file parses and names only existing packages, nodes and files.
  find_package(roslaunch QUIET)
  if(roslaunch_FOUND)
    roslaunch_add_file_check(launch IGNORE_UNSET_ARGS)
  endif()
endif()
