# The ROS 1 side (docs/ros.md): the adhuc_msgs messages, generated at build
# time by Debian's gencpp as catkin would, and adhuc_node.
set(ADHUC_MSGS_SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/adhuc_msgs)
set(ADHUC_MSGS_INCLUDE ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(ADHUC_MSGS_HEADERS)
foreach(msg Person People)
  set(header ${ADHUC_MSGS_INCLUDE}/adhuc_msgs/${msg}.h)
  add_custom_command(OUTPUT ${header}
    COMMAND ${ADHUC_ROS_PYTHON} ${ADHUC_GENCPP} ${ADHUC_MSGS_SOURCE}/msg/${msg}.msg
            -p adhuc_msgs -o ${ADHUC_MSGS_INCLUDE}/adhuc_msgs -e ${ADHUC_GENCPP_TEMPLATES}
            -I adhuc_msgs:${ADHUC_MSGS_SOURCE}/msg -I std_msgs:${ADHUC_STD_MSGS_DIR}
            -I geometry_msgs:${ADHUC_GEOMETRY_MSGS_DIR}
    DEPENDS ${ADHUC_MSGS_SOURCE}/msg/${msg}.msg ${ADHUC_MSGS_SOURCE}/msg/Person.msg
    COMMENT "Generating adhuc_msgs/${msg}.h (gencpp)"
    VERBATIM)
  list(APPEND ADHUC_MSGS_HEADERS ${header})
endforeach()
add_custom_target(adhuc_msgs_generated DEPENDS ${ADHUC_MSGS_HEADERS})
add_library(adhuc_msgs INTERFACE)
target_include_directories(adhuc_msgs INTERFACE ${ADHUC_MSGS_INCLUDE})
add_dependencies(adhuc_msgs adhuc_msgs_generated)

# The node: its ROS half (C++17) and its engine half (C++20, the library's
# headers and the CLI's drawing).
add_library(adhuc_node_engine OBJECT adhuc_ros/node_engine.cpp)
target_include_directories(adhuc_node_engine PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/host)
target_link_libraries(adhuc_node_engine PRIVATE adhuc::adhuc opencv_core opencv_imgproc nlohmann_json::nlohmann_json)
adhuc_project_options(adhuc_node_engine)

add_executable(adhuc_node adhuc_ros/node_main.cpp $<TARGET_OBJECTS:adhuc_node_engine>)
adhuc_ros1_unit(adhuc_node)
target_link_libraries(adhuc_node PRIVATE adhuc::adhuc adhuc_msgs PkgConfig::ROSCPP ${ADHUC_MESSAGE_FILTERS_LIBRARY}
                                         opencv_core opencv_imgproc)
set_target_properties(adhuc_node PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin
                                            INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
target_compile_definitions(adhuc_node PRIVATE
  ADHUC_DEFAULT_ACTIVITY_MODEL="${PROJECT_SOURCE_DIR}/models/activity_sim.json")
install(TARGETS adhuc_node RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# What a ~people topic delivers: rate, drops, latency (docs/ros.md).
add_executable(adhuc_people_stats adhuc_ros/people_stats.cpp)
adhuc_ros1_unit(adhuc_people_stats)
target_link_libraries(adhuc_people_stats PRIVATE adhuc_msgs PkgConfig::ROSCPP)
set_target_properties(adhuc_people_stats PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
install(TARGETS adhuc_people_stats RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${ADHUC_MSGS_INCLUDE}/adhuc_msgs DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# The two ROS packages as roslaunch and rospack find them: a folder with
# package.xml on ROS_PACKAGE_PATH (Debian's default: /usr/share), the node
# inside it. In the build tree: build/ros/packages (docs/ros.md); installed:
# PREFIX/share/adhuc_ros and PREFIX/share/adhuc_msgs.
set(ADHUC_ROS_PACKAGES ${CMAKE_CURRENT_BINARY_DIR}/packages)
file(MAKE_DIRECTORY ${ADHUC_ROS_PACKAGES}/adhuc_ros ${ADHUC_ROS_PACKAGES}/adhuc_msgs)
add_custom_target(adhuc_ros_packages ALL
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/adhuc_ros/package.xml
          ${ADHUC_ROS_PACKAGES}/adhuc_ros/package.xml
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${CMAKE_CURRENT_SOURCE_DIR}/adhuc_ros/launch
          ${ADHUC_ROS_PACKAGES}/adhuc_ros/launch
  COMMAND ${CMAKE_COMMAND} -E create_symlink $<TARGET_FILE:adhuc_node> ${ADHUC_ROS_PACKAGES}/adhuc_ros/adhuc_node
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${ADHUC_MSGS_SOURCE} ${ADHUC_ROS_PACKAGES}/adhuc_msgs
  DEPENDS adhuc_node
  COMMENT "ROS packages adhuc_ros and adhuc_msgs in ${ADHUC_ROS_PACKAGES}"
  VERBATIM)
install(FILES adhuc_ros/package.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/adhuc_ros)
install(DIRECTORY adhuc_ros/launch DESTINATION ${CMAKE_INSTALL_DATADIR}/adhuc_ros)
install(DIRECTORY adhuc_msgs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/adhuc_msgs)
file(RELATIVE_PATH ADHUC_NODE_FROM_SHARE /p/${CMAKE_INSTALL_DATADIR}/adhuc_ros /p/${CMAKE_INSTALL_BINDIR}/adhuc_node)
install(CODE "execute_process(COMMAND \${CMAKE_COMMAND} -E create_symlink ${ADHUC_NODE_FROM_SHARE}
  \$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DATADIR}/adhuc_ros/adhuc_node)")

# The node under a real rosmaster (tests/ros/test_node.cpp).
if(ADHUC_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_executable(adhuc_ros_tests ${PROJECT_SOURCE_DIR}/tests/ros/test_node.cpp)
  adhuc_ros1_unit(adhuc_ros_tests)
  target_link_libraries(adhuc_ros_tests PRIVATE adhuc_msgs PkgConfig::ROSCPP GTest::gtest GTest::gtest_main
                                                nlohmann_json::nlohmann_json ${ADHUC_ROSBAG_LIBRARIES})
  target_compile_definitions(adhuc_ros_tests PRIVATE ADHUC_CLI_PATH="$<TARGET_FILE:adhuc_cli>"
                                                     ADHUC_NODE_PATH="$<TARGET_FILE:adhuc_node>")
  target_compile_definitions(adhuc_ros_tests PRIVATE ADHUC_ROS_PACKAGES="${ADHUC_ROS_PACKAGES}")
  add_dependencies(adhuc_ros_tests adhuc_node adhuc_cli adhuc_ros_packages)
  # COST 100: started first on a fresh clone (the two-node test takes 30-100 s;
  # tests/CMakeLists.txt says why).
  gtest_discover_tests(adhuc_ros_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ros COST 100)
endif()
