find_package(GTest REQUIRED)
include(GoogleTest)

# One binary per area; tests run in parallel under CTest. PREFIX, if given,
# starts every test's CTest name, so `ctest -R PREFIX` selects the area.
# PROPERTIES, if given, are more CTest properties for every test of the binary.
function(binlight_test name)
  cmake_parse_arguments(ARG "" "PREFIX" "SOURCES;LIBS;LABELS;PROPERTIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_PREFIX "${ARG_PREFIX}"
                       PROPERTIES LABELS "${ARG_LABELS}" ENVIRONMENT "BINLIGHT_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
                                  ${ARG_PROPERTIES})
endfunction()

binlight_test(geom_test SOURCES unit/convex_hull_test.cpp unit/lens_test.cpp unit/pose_test.cpp LIBS binlight_geom
              LABELS unit)
binlight_test(util_test SOURCES unit/config_reader_test.cpp unit/toml_writer_test.cpp LIBS binlight_util LABELS unit)
binlight_test(light_pattern_test SOURCES unit/pattern_test.cpp unit/code_table_test.cpp LIBS binlight_light
              LABELS unit)
binlight_test(sim_test
  SOURCES sim/solid_test.cpp sim/scene_test.cpp sim/pile_test.cpp sim/world_test.cpp sim/devices_test.cpp
          sim/capture_test.cpp sim/config_files_test.cpp sim/decode_test.cpp sim/line_scan_test.cpp
          sim/segmentation_test.cpp
  LIBS binlight_sim binlight_capture opencv_core opencv_imgcodecs
  LABELS sim)
binlight_test(sim_picking_test SOURCES sim/sim_picking_test.cpp LIBS binlight_sim_picking LABELS sim)
binlight_test(drivers_test SOURCES unit/drivers_test.cpp LIBS binlight_drivers_system binlight_drivers_mock
              LABELS unit)
binlight_test(cloud_test SOURCES cloud/normals_test.cpp cloud/outliers_test.cpp cloud/segmentation_split_test.cpp
              support/allocation_counter.cpp
              LIBS binlight_cloud
              LABELS unit)
binlight_test(fit_test
              SOURCES fit/models_test.cpp fit/ransac_test.cpp fit/fitter_test.cpp fit/cylinder_bias_test.cpp
                      fit/allocation_test.cpp fit/rotational_test.cpp fit/surface_test.cpp fit/least_squares_test.cpp
                      fit/extent_test.cpp
                      support/allocation_counter.cpp
                      support/malloc_counter.cpp
              LIBS binlight_fit LABELS unit PREFIX fit.)
binlight_test(light_decoder_test
              SOURCES light/stripe_decoder_test.cpp light/phase_decoder_test.cpp light/triangulator_test.cpp
                      light/line_decoder_test.cpp light/light_plane_test.cpp support/allocation_counter.cpp
              LIBS binlight_light LABELS unit)
binlight_test(part_finder_test SOURCES sim/part_finder_test.cpp support/allocation_counter.cpp
                                          support/malloc_counter.cpp
              LIBS binlight_pick binlight_sim binlight_sim_picking LABELS sim)
binlight_test(decode_command_test SOURCES sim/decode_command_test.cpp
              LIBS binlight_cli_commands binlight_sim binlight_util nlohmann_json::nlohmann_json opencv_core
                   opencv_imgcodecs
              LABELS sim)
binlight_test(process_command_test SOURCES sim/process_command_test.cpp
              LIBS binlight_cli_commands binlight_sim binlight_util nlohmann_json::nlohmann_json LABELS sim)
# Real captures from ../shared/data; each test skips, saying so, without them.
binlight_test(real_data_test SOURCES real/real_data_test.cpp
              LIBS binlight_cli_commands binlight_capture opencv_core opencv_imgcodecs opencv_structured_light
                   Eigen3::Eigen
              LABELS real)
binlight_test(calib_test SOURCES calib/hand_eye_test.cpp support/allocation_counter.cpp LIBS binlight_calib
              LABELS unit PREFIX calib.)
binlight_test(ball_finder_test SOURCES sim/ball_finder_test.cpp LIBS binlight_calib binlight_sim LABELS sim
              PREFIX calib.)
# The simulator's solids are the independent reference for the pick geometry.
binlight_test(pick_test
              SOURCES pick/part_model_test.cpp pick/gripper_model_test.cpp pick/collision_test.cpp
                      pick/pose_format_test.cpp pick/shipped_models_test.cpp support/allocation_counter.cpp
              LIBS binlight_pick binlight_sim
              LABELS unit PREFIX pick.)
binlight_test(protocol_test
              SOURCES protocol/text_parser_test.cpp protocol/line_assembler_test.cpp protocol/text_format_test.cpp
                      protocol/modbus_map_test.cpp protocol/can_framing_test.cpp protocol/allocation_test.cpp
                      support/allocation_counter.cpp
              LIBS binlight_protocol LABELS unit PREFIX protocol.)
# The cell: hand-off between threads, the pick book, the sequencer, the
# scan pipeline on simulated frames.
binlight_test(cell_test SOURCES cell/handoff_test.cpp cell/pick_book_test.cpp cell/sequencer_test.cpp
              LIBS binlight_cell binlight_sim Threads::Threads LABELS unit PREFIX cell.)
binlight_test(scan_pipeline_test SOURCES cell/scan_pipeline_test.cpp support/allocation_counter.cpp
                                          support/malloc_counter.cpp
              LIBS binlight_cell binlight_sim LABELS sim
              PREFIX cell.)
# binlightd as a process on the simulated cell, driven over real sockets.
binlight_test(daemon_test SOURCES daemon/daemon_test.cpp support/daemon_process.cpp LIBS binlight_options PkgConfig::LIBMODBUS
              LABELS sim
              PREFIX daemon.)
target_compile_definitions(daemon_test PRIVATE BINLIGHTD_PATH="$<TARGET_FILE:binlightd>"
                                               BINLIGHT_PATH="$<TARGET_FILE:binlight>"
                                               BINLIGHT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(daemon_test binlightd binlight)
# Hardware-in-the-loop replay: simulated captures through binlightd's
# replay camera, robots on TCP, a pty and Modbus, picks judged on the truth.
binlight_test(replay_cell_test SOURCES daemon/replay_test.cpp support/daemon_process.cpp
              LIBS binlight_daemon PkgConfig::LIBMODBUS LABELS sim PREFIX daemon.)
target_compile_definitions(replay_cell_test PRIVATE BINLIGHTD_PATH="$<TARGET_FILE:binlightd>"
                                                    BINLIGHT_PATH="$<TARGET_FILE:binlight>"
                                                    BINLIGHT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(replay_cell_test binlightd binlight)
# Hand-eye calibration through binlightd: a knocked camera put right by
# CAL ADD / CAL SOLVE, held against the simulator's truth.
binlight_test(calibration_cell_test SOURCES daemon/calibration_test.cpp support/daemon_process.cpp
              LIBS binlight_sim binlight_pick binlight_capture LABELS sim PREFIX daemon.)
target_compile_definitions(calibration_cell_test PRIVATE BINLIGHTD_PATH="$<TARGET_FILE:binlightd>"
                                                         BINLIGHT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(calibration_cell_test binlightd)
# binlightd against hostile clients, with a latency bound for a well-behaved
# one: run alone, since another test scanning on the same two cores would
# measure that test, not the daemon.
binlight_test(hostile_test SOURCES daemon/hostile_test.cpp support/daemon_process.cpp
              LIBS binlight_options nlohmann_json::nlohmann_json Threads::Threads
              LABELS sim PREFIX daemon. PROPERTIES RUN_SERIAL TRUE)
# The daemon's memory over many scan cycles (BINLIGHT_SOAK_CYCLES, 10,000 by
# default) on the replay cell (minutes) and the simulated cell (2 to 2.5
# hours on this shared two-core machine); `ctest -L soak`.
binlight_test(soak_test SOURCES daemon/soak_test.cpp support/daemon_process.cpp LIBS binlight_options
              LABELS soak PREFIX daemon. PROPERTIES TIMEOUT 21600)
foreach(target hostile_test soak_test)
  target_compile_definitions(${target} PRIVATE BINLIGHTD_PATH="$<TARGET_FILE:binlightd>"
                                               BINLIGHT_PATH="$<TARGET_FILE:binlight>"
                                               BINLIGHT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(${target} binlightd binlight)
endforeach()
# Robot-link transports against real peers: a pty pair for serial, libmodbus's
# own client (and mbpoll when installed) for Modbus, a datagram socket pair
# standing in for SocketCAN where the kernel has no CAN.
binlight_test(serial_test SOURCES drivers/serial_test.cpp LIBS binlight_drivers_serial binlight_protocol
              LABELS unit PREFIX drivers.)
binlight_test(modbus_test SOURCES drivers/modbus_test.cpp
              LIBS binlight_drivers_modbus binlight_protocol PkgConfig::LIBMODBUS Threads::Threads
              LABELS unit PREFIX drivers.)
binlight_test(can_test SOURCES drivers/can_test.cpp LIBS binlight_drivers_can binlight_protocol
              LABELS unit PREFIX drivers.)
binlight_test(replay_test SOURCES drivers/replay_test.cpp support/allocation_counter.cpp support/malloc_counter.cpp
              LIBS binlight_drivers_replay binlight_cell binlight_sim binlight_capture opencv_core LABELS unit
              PREFIX drivers.)
# The install rules and the unit file (systemd-analyze verify where present).
add_test(NAME install_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh ${PROJECT_BINARY_DIR})
set_tests_properties(install_test PROPERTIES LABELS unit)
# The diagnostic sockets: the server on real Unix sockets, the binlight CLI
# (a child process) against it.
binlight_test(diagnostic_test SOURCES daemon/diagnostic_test.cpp
              LIBS binlight_daemon binlight_cli_commands nlohmann_json::nlohmann_json Threads::Threads
              LABELS unit PREFIX diag.)
target_compile_definitions(diagnostic_test PRIVATE BINLIGHT_PATH="$<TARGET_FILE:binlight>"
                                                   BINLIGHT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(diagnostic_test binlight)
# GCC 12 warns of maybe-uninitialized std::function members inside
# libstdc++'s std::regex when built with AddressSanitizer (a false
# positive of the compiler, not of this test).
if(BINLIGHT_SANITIZE)
  target_compile_options(diagnostic_test PRIVATE -Wno-maybe-uninitialized)
endif()
# The Aravis camera driver against Aravis's fake GigE Vision camera on the
# loopback interface (aravis-tools); skips without it. The fake camera
# answers on the fixed GVCP port 3956, so these tests run one at a time.
binlight_test(aravis_test SOURCES drivers/aravis_test.cpp LIBS binlight_drivers_aravis binlight_drivers_system
              LABELS aravis PREFIX drivers. PROPERTIES RUN_SERIAL TRUE)
# The gpiod lines and the DLP projector through the libgpiod calls they
# make, on an in-memory stand-in for libgpiod: the kernels of the
# development machines have no GPIO (no gpiochip, no gpio-sim). The driver
# sources are built into this test and the stand-in, a shared library, is
# linked in place of libgpiod; nothing is preloaded, so it runs under the
# sanitizers too.
add_library(binlight_gpiod_standin SHARED support/gpiod_standin.cpp)
target_link_libraries(binlight_gpiod_standin PRIVATE binlight_options Threads::Threads)
target_include_directories(binlight_gpiod_standin PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
binlight_test(gpiod_test SOURCES drivers/gpiod_test.cpp ${BINLIGHT_GPIOD_SOURCES}
              LIBS binlight_hal binlight_gpiod_standin LABELS unit PREFIX drivers.)
# The real cell: its configuration, the example real cell, its devices
# failing with the reason, `binlight patterns`. One test starts the fake
# GigE Vision camera on its fixed port: run alone.
binlight_test(real_cell_test SOURCES daemon/real_cell_test.cpp
              LIBS binlight_daemon binlight_cli_commands binlight_drivers_system binlight_util opencv_core
                   opencv_imgcodecs
              LABELS unit PREFIX daemon. PROPERTIES RUN_SERIAL TRUE)
target_compile_definitions(real_cell_test PRIVATE BINLIGHTD_PATH="$<TARGET_FILE:binlightd>"
                                                  BINLIGHT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(real_cell_test binlightd)
