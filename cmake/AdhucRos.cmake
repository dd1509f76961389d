# ROS 1 (Debian 12's ros_comm 1.15 packages, installed by tools/setup.sh):
# bag sources and outputs in the library, adhuc_node and its messages.
#
# ADHUC_WITH_ROS: AUTO (the default) builds it where the packages are found,
# ON requires them, OFF leaves it out (bag: sources then say the build has no
# ROS). Sets ADHUC_HAVE_ROS.
#
# ROS 1's generated messages do not compile as C++20 (std::allocator<void>::
# rebind is gone), so every unit that includes a ROS header is C++17 and
# talks to the engine only through host/ros1/ros_messages.hpp.
set(ADHUC_WITH_ROS AUTO CACHE STRING "ROS 1 support: AUTO, ON or OFF")
set_property(CACHE ADHUC_WITH_ROS PROPERTY STRINGS AUTO ON OFF)

set(ADHUC_HAVE_ROS OFF)
if(NOT ADHUC_WITH_ROS STREQUAL "OFF")
  find_path(ADHUC_ROSBAG_INCLUDE_DIR rosbag/bag.h)
  find_path(ADHUC_SENSOR_MSGS_INCLUDE_DIR sensor_msgs/Image.h)
  # rosbag/bag.h includes pluginlib, which Debian ships in folders of its own.
  find_path(ADHUC_PLUGINLIB_INCLUDE_DIR pluginlib/class_loader.hpp PATH_SUFFIXES pluginlib)
  find_path(ADHUC_CLASS_LOADER_INCLUDE_DIR class_loader/multi_library_class_loader.hpp
            PATH_SUFFIXES class_loader)
  find_path(ADHUC_RCPPUTILS_INCLUDE_DIR rcpputils/shared_library.hpp PATH_SUFFIXES rcpputils)
  find_path(ADHUC_RCUTILS_INCLUDE_DIR rcutils/shared_library.h PATH_SUFFIXES rcutils)
  find_path(ADHUC_AMENT_INDEX_INCLUDE_DIR ament_index_cpp/get_package_prefix.hpp
            PATH_SUFFIXES ament_index_cpp)
  set(_ros_found TRUE)
  set(ADHUC_ROSBAG_LIBRARIES)
  foreach(lib rosbag_storage roslz4 roscpp_serialization rostime cpp_common console_bridge
              boost_filesystem)
    find_library(ADHUC_ROS_LIB_${lib} ${lib})
    if(NOT ADHUC_ROS_LIB_${lib})
      set(_ros_found FALSE)
    endif()
    list(APPEND ADHUC_ROSBAG_LIBRARIES ${ADHUC_ROS_LIB_${lib}})
  endforeach()
  pkg_check_modules(ROSCPP IMPORTED_TARGET roscpp)
  find_library(ADHUC_MESSAGE_FILTERS_LIBRARY message_filters)
  # gencpp runs under Debian's own Python, where genmsg is installed.
  find_program(ADHUC_ROS_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
  find_program(ADHUC_GENCPP gen_cpp.py PATHS /usr/lib/gencpp NO_DEFAULT_PATH)
  find_path(ADHUC_GENCPP_TEMPLATES msg.h.template PATHS /usr/share/gencpp NO_DEFAULT_PATH)
  find_path(ADHUC_STD_MSGS_DIR Header.msg PATHS /usr/share/std_msgs/msg NO_DEFAULT_PATH)
  find_path(ADHUC_GEOMETRY_MSGS_DIR Point.msg PATHS /usr/share/geometry_msgs/msg NO_DEFAULT_PATH)
  find_program(ADHUC_ROSMASTER rosmaster)
  find_program(ADHUC_ROSBAG rosbag)
  foreach(dir ROSBAG SENSOR_MSGS PLUGINLIB CLASS_LOADER RCPPUTILS RCUTILS AMENT_INDEX)
    if(NOT ADHUC_${dir}_INCLUDE_DIR)
      set(_ros_found FALSE)
    endif()
  endforeach()
  foreach(v ROSCPP_FOUND ADHUC_MESSAGE_FILTERS_LIBRARY ADHUC_ROS_PYTHON ADHUC_GENCPP
            ADHUC_GENCPP_TEMPLATES ADHUC_STD_MSGS_DIR ADHUC_GEOMETRY_MSGS_DIR)
    if(NOT ${v})
      set(_ros_found FALSE)
    endif()
  endforeach()
  if(_ros_found)
    set(ADHUC_HAVE_ROS ON)
    set(ADHUC_ROS_INCLUDE_DIRS ${ADHUC_ROSBAG_INCLUDE_DIR} ${ADHUC_SENSOR_MSGS_INCLUDE_DIR}
        ${ADHUC_PLUGINLIB_INCLUDE_DIR} ${ADHUC_CLASS_LOADER_INCLUDE_DIR}
        ${ADHUC_RCPPUTILS_INCLUDE_DIR} ${ADHUC_RCUTILS_INCLUDE_DIR}
        ${ADHUC_AMENT_INDEX_INCLUDE_DIR})
    message(STATUS "ROS 1: found (bag sources and outputs, adhuc_node)")
  elseif(ADHUC_WITH_ROS STREQUAL "ON")
    message(FATAL_ERROR "ADHUC_WITH_ROS=ON but Debian's ROS 1 packages are missing "
                        "(tools/setup.sh installs them: librosbag-dev libroscpp-dev ...)")
  else()
    message(STATUS "ROS 1: not found; bag sources and adhuc_node are left out")
  endif()
endif()

# A C++17 unit of the project's that includes ROS headers.
function(adhuc_ros1_unit target)
  set_target_properties(${target} PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
  target_include_directories(${target} SYSTEM PRIVATE ${ADHUC_ROS_INCLUDE_DIRS})
  target_include_directories(${target} PRIVATE ${CMAKE_SOURCE_DIR}/host)
  adhuc_project_options(${target})
endfunction()

# Cached for scripts that read the build's configuration (tools/fuzz.sh).
set(ADHUC_HAVE_ROS ${ADHUC_HAVE_ROS} CACHE INTERNAL "ROS 1 found and built" FORCE)
