add_executable(adhuc_cli adhuc/main.cpp adhuc/sim_command.cpp adhuc/track_commands.cpp
  adhuc/features_command.cpp adhuc/recognition_commands.cpp)
set_target_properties(adhuc_cli PROPERTIES OUTPUT_NAME adhuc RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(adhuc_cli PRIVATE adhuc::adhuc opencv_core opencv_imgproc opencv_imgcodecs
                                        nlohmann_json::nlohmann_json)
target_include_directories(adhuc_cli PRIVATE ${PROJECT_SOURCE_DIR})
adhuc_project_options(adhuc_cli)
install(TARGETS adhuc_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
