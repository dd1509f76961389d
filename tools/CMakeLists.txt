add_executable(adhuc_cli adhuc/main.cpp adhuc/arguments.cpp adhuc/sim_command.cpp adhuc/track_commands.cpp
  adhuc/features_command.cpp adhuc/recognition_commands.cpp adhuc/run_command.cpp
  adhuc/convert_command.cpp)
set_target_properties(adhuc_cli PROPERTIES OUTPUT_NAME adhuc RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(adhuc_cli PRIVATE adhuc::adhuc opencv_core opencv_imgproc opencv_imgcodecs
                                        opencv_videoio
                                        nlohmann_json::nlohmann_json)
target_include_directories(adhuc_cli PRIVATE ${PROJECT_SOURCE_DIR})
# The shipped activity model (models/README.md): the demo's and run's default,
# found beside an installed program (../share/adhuc/models) or in the source
# tree it was built from.
target_compile_definitions(adhuc_cli PRIVATE
  ADHUC_DEFAULT_ACTIVITY_MODEL="${PROJECT_SOURCE_DIR}/models/activity_sim.json"
  ADHUC_INSTALLED_MODELS="${CMAKE_INSTALL_DATADIR}/adhuc/models")
adhuc_project_options(adhuc_cli)
adhuc_precompile(adhuc_cli <opencv2/core.hpp>)
install(TARGETS adhuc_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${PROJECT_SOURCE_DIR}/models/activity_sim.json
        DESTINATION ${CMAKE_INSTALL_DATADIR}/adhuc/models)
# The installed program finds the installed library from any prefix
# (RUNPATH $ORIGIN/../lib), without LD_LIBRARY_PATH.
set_target_properties(adhuc_cli PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
