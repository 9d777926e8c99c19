# The core. Lower layers never include higher ones (README.md, layout).

add_library(binlight_util STATIC util/config_reader.cpp util/toml_writer.cpp)
target_link_libraries(binlight_util PUBLIC binlight_options tomlplusplus::tomlplusplus)

# The robot protocol: parsing and formatting only, no I/O (ROBOT-PROTOCOL.md).
add_library(binlight_protocol STATIC protocol/text_parser.cpp protocol/line_assembler.cpp protocol/text_format.cpp
                                 protocol/modbus_map.cpp protocol/can_framing.cpp)
target_link_libraries(binlight_protocol PUBLIC binlight_options)

add_library(binlight_geom STATIC geom/convex_hull.cpp geom/lens.cpp geom/pose.cpp)
target_link_libraries(binlight_geom PUBLIC binlight_options Eigen3::Eigen)

add_library(binlight_cloud STATIC cloud/normals.cpp cloud/outliers.cpp cloud/working_cloud.cpp cloud/bin_model.cpp
                              cloud/segmentation.cpp)
target_link_libraries(binlight_cloud PUBLIC binlight_options Eigen3::Eigen)

add_library(binlight_fit STATIC fit/models.cpp fit/refiner.cpp fit/fitter.cpp fit/extent.cpp
                            fit/rotational.cpp fit/profile_match.cpp fit/surface_fitter.cpp)
target_link_libraries(binlight_fit PUBLIC binlight_options Eigen3::Eigen)

# Hand-eye calibration: the ball on the robot's tool and the solver.
add_library(binlight_calib STATIC calib/hand_eye.cpp calib/ball_finder.cpp)
target_link_libraries(binlight_calib PUBLIC binlight_options binlight_geom binlight_cloud binlight_fit Eigen3::Eigen)

add_library(binlight_light STATIC light/pattern.cpp light/code_table.cpp light/stripe_decoder.cpp
                              light/phase_decoder.cpp light/triangulator.cpp light/line_decoder.cpp
                              light/light_plane.cpp light/line_triangulator.cpp)
target_link_libraries(binlight_light PUBLIC binlight_options binlight_geom)

# Part and gripper models, the gripper collision check, robot pose formats.
add_library(binlight_pick STATIC pick/part_shape.cpp pick/model_files.cpp pick/gripper_model.cpp
                             pick/part_model.cpp pick/collision.cpp pick/pose_format.cpp pick/part_finder.cpp
                             pick/pick_planner.cpp)
target_link_libraries(binlight_pick PUBLIC binlight_options binlight_geom binlight_util binlight_cloud binlight_fit
                      Eigen3::Eigen)

add_library(binlight_cell STATIC cell/cell_config.cpp cell/scan_report.cpp cell/scan_pipeline.cpp cell/pick_book.cpp
                          cell/sequencer.cpp cell/controller.cpp cell/scan_archive.cpp)
target_link_libraries(binlight_cell PUBLIC binlight_hal binlight_light binlight_pick binlight_calib binlight_protocol PRIVATE binlight_util)

add_library(binlight_capture STATIC capture/capture.cpp capture/opencv_calibration.cpp capture/ply.cpp)
target_link_libraries(binlight_capture
  PUBLIC binlight_geom binlight_light
  PRIVATE binlight_util nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_imgcodecs)

# What binlightd and binlight agree on for the diagnostic sockets.
add_library(binlight_diagnostic_protocol STATIC daemon/diagnostic_protocol.cpp)
target_link_libraries(binlight_diagnostic_protocol PUBLIC binlight_options)

add_library(binlight_cli_commands STATIC cli/decode_command.cpp cli/line_decode_command.cpp cli/stripe_scan.cpp
                                     cli/process_command.cpp cli/daemon_client.cpp cli/diagnostic_commands.cpp
                                     cli/patterns_command.cpp)
target_link_libraries(binlight_cli_commands
  PUBLIC binlight_light binlight_capture binlight_cell binlight_pick binlight_diagnostic_protocol
  PRIVATE binlight_util nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_imgcodecs)

# The cell configuration `binlight process` reads unless told otherwise.
set(BINLIGHT_DEFAULT_CELL_CONFIG "${PROJECT_SOURCE_DIR}/firmware_config/sim-cell.toml" CACHE STRING
    "cell configuration file the tools read by default")
add_executable(binlight cli/binlight_main.cpp)
target_compile_definitions(binlight PRIVATE BINLIGHT_DEFAULT_CELL_CONFIG="${BINLIGHT_DEFAULT_CELL_CONFIG}")
target_link_libraries(binlight PRIVATE binlight_cli_commands CLI11::CLI11)
install(TARGETS binlight RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The cell daemon: the threads, the I/O loop and the device wiring.
add_library(binlight_daemon STATIC daemon/cell_runtime.cpp daemon/io_loop.cpp daemon/cell_devices.cpp
                            daemon/sim_cell.cpp daemon/replay_cell.cpp daemon/real_cell.cpp daemon/truth_judge.cpp daemon/scan_recorder.cpp
                            daemon/replay_queue.cpp
                            daemon/diagnostic_server.cpp)
target_link_libraries(binlight_daemon PUBLIC binlight_cell binlight_protocol binlight_drivers_net binlight_drivers_serial
                      binlight_drivers_modbus binlight_drivers_can binlight_drivers_replay binlight_drivers_aravis
                      binlight_drivers_gpiod binlight_sim
                      binlight_sim_picking
                      binlight_diagnostic_protocol Threads::Threads
                      PRIVATE binlight_cli_commands nlohmann_json::nlohmann_json opencv_core)
add_executable(binlightd daemon/binlightd_main.cpp)
target_compile_definitions(binlightd PRIVATE BINLIGHT_DEFAULT_CELL_CONFIG="${BINLIGHT_DEFAULT_CELL_CONFIG}")
target_link_libraries(binlightd PRIVATE binlight_daemon binlight_capture binlight_drivers_system CLI11::CLI11
                      PkgConfig::LIBSYSTEMD)
install(TARGETS binlightd RUNTIME DESTINATION ${CMAKE_INSTALL_SBINDIR})
