# A project outside the engine's tree that uses the installed package.
cmake_minimum_required(VERSION 3.20)
project(adhuc_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(adhuc 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE adhuc::adhuc)
