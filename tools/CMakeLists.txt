add_executable(binlight-sim sim/binlight_sim.cpp)
target_compile_definitions(binlight-sim PRIVATE BINLIGHT_VERSION="${PROJECT_VERSION}")
target_link_libraries(binlight-sim PRIVATE binlight_sim binlight_capture binlight_util CLI11::CLI11
                      opencv_core opencv_imgproc opencv_imgcodecs)
install(TARGETS binlight-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

find_package(benchmark REQUIRED)
add_executable(light_bench bench/light_bench.cpp)
target_link_libraries(light_bench PRIVATE binlight_sim binlight_light binlight_util benchmark::benchmark
                      opencv_core opencv_structured_light)
add_executable(cloud_bench bench/cloud_bench.cpp)
target_link_libraries(cloud_bench PRIVATE binlight_cloud binlight_sim benchmark::benchmark)
add_test(NAME cloud_bench COMMAND cloud_bench --benchmark_min_time=0.2)
set_tests_properties(cloud_bench PROPERTIES LABELS bench)

add_executable(pick_bench bench/pick_bench.cpp)
target_compile_definitions(pick_bench PRIVATE BINLIGHT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(pick_bench PRIVATE binlight_pick binlight_sim benchmark::benchmark)
add_test(NAME pick_bench COMMAND pick_bench --benchmark_min_time=0.2)
set_tests_properties(pick_bench PROPERTIES LABELS bench)

add_executable(binlight-decode-bench bench/decode_bench.cpp)
target_link_libraries(binlight-decode-bench PRIVATE binlight_capture binlight_light CLI11::CLI11
                      nlohmann_json::nlohmann_json opencv_core opencv_structured_light)
# The tool keeps working: a small simulated capture, two scans in two bands.
add_test(NAME decode_bench_smoke
         COMMAND sh -c "rm -rf decode-bench-smoke && $<TARGET_FILE:binlight-sim> --quiet --seed 3 \
                        --set camera.width=320 --set camera.height=256 --set camera.fx=600 --set camera.fy=600 \
                        --set patterns.rows=true --out decode-bench-smoke && \
                        $<TARGET_FILE:binlight-decode-bench> decode-bench-smoke --repeat 2 --bands 2 --opencv --json")
set_tests_properties(decode_bench_smoke PROPERTIES LABELS unit PASS_REGULAR_EXPRESSION "get_proj_pixel_loop_ms")
# Runnable with `ctest -L bench`, never part of the default test run.
add_test(NAME light_bench COMMAND light_bench --benchmark_min_time=0.2)
set_tests_properties(light_bench PROPERTIES LABELS bench)

# The offline search behind CodeFamily::long_run's constants; built so it
# keeps compiling, run by hand (see its header).
add_executable(long_run_search codes/long_run_search.cpp)
target_link_libraries(long_run_search PRIVATE binlight_options)

# The part finder against the simulator's truth over random bins (issue
# figures): `binlight-eval --scenes 50`. The smoke test keeps it running.
add_executable(binlight-eval eval/binlight_eval.cpp)
target_compile_definitions(binlight-eval PRIVATE BINLIGHT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(binlight-eval PRIVATE binlight_sim_picking CLI11::CLI11 nlohmann_json::nlohmann_json)
add_test(NAME eval_smoke COMMAND binlight-eval --scenes 1 --first-seed 3)
set_tests_properties(eval_smoke PROPERTIES LABELS sim PASS_REGULAR_EXPRESSION "detected")

# A simulated robot controller over the protocol's text dialect (the main job).
add_executable(binlight-robot-sim robot/binlight_robot_sim.cpp)
target_link_libraries(binlight-robot-sim PRIVATE CLI11::CLI11 Eigen3::Eigen)
install(TARGETS binlight-robot-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Robot request latency of a running binlightd while it scans back to back.
add_executable(binlight-latency bench/latency_bench.cpp)
target_link_libraries(binlight-latency PRIVATE CLI11::CLI11 PkgConfig::LIBMODBUS Threads::Threads)
# `ctest -L bench -R latency`: the daemon on the simulated cell with a
# Modbus link, 100,000 requests from 4 text clients while it scans; the
# daemon and the measuring threads at SCHED_FIFO where allowed
# (docs/daemon.md, "Measured").
add_test(NAME latency_bench
         COMMAND sh -c "$<TARGET_FILE:binlightd> --config ${PROJECT_SOURCE_DIR}/firmware_config/sim-cell.toml \
                        --set link.0.port=50291 --set 'link.1.type=\"modbus_tcp\"' --set link.1.port=50292 \
                        --set realtime.fifo_priority=20 \
                        --set 'diagnostics.run_dir=\"${CMAKE_CURRENT_BINARY_DIR}/latency-run\"' & daemon=$!; \
                        $<TARGET_FILE:binlight-latency> --port 50291 --modbus-port 50292 --requests 100000 --fifo 10; \
                        status=$?; kill $daemon; wait $daemon; exit $status")
set_tests_properties(latency_bench PROPERTIES LABELS bench)
