# Implementations of hal/: the simulated cell now; real drivers beside it.

add_library(binlight_sim STATIC
  sim/solid.cpp
  sim/scene.cpp
  sim/pile.cpp
  sim/world.cpp
  sim/sim_devices.cpp
  sim/sim_capture.cpp
  sim/sim_scan.cpp)
target_link_libraries(binlight_sim
  PUBLIC binlight_hal binlight_geom binlight_light binlight_cloud binlight_util Eigen3::Eigen
  PRIVATE binlight_capture opencv_core opencv_imgproc opencv_imgcodecs Threads::Threads)

# Picks judged against the simulator's truth; apart from binlight_sim so the
# simulator itself stays free of src/pick.
add_library(binlight_sim_picking STATIC sim/sim_picking.cpp)
target_link_libraries(binlight_sim_picking PUBLIC binlight_sim binlight_pick binlight_cloud)

add_library(binlight_drivers_system STATIC system/system_clock.cpp)
target_link_libraries(binlight_drivers_system PUBLIC binlight_hal)

add_library(binlight_drivers_mock STATIC mock/memory_link.cpp)
target_link_libraries(binlight_drivers_mock PUBLIC binlight_hal)

# TCP for the robot links.
add_library(binlight_drivers_net STATIC net/tcp_socket.cpp net/spare_descriptor.cpp)
target_link_libraries(binlight_drivers_net PUBLIC binlight_hal)

# termios serial ports for the text robot link (and the Modbus RTU settings).
add_library(binlight_drivers_serial STATIC serial/serial_port.cpp)
target_link_libraries(binlight_drivers_serial PUBLIC binlight_hal)

# Modbus TCP server and RTU slave on libmodbus, serving the register map.
add_library(binlight_drivers_modbus STATIC modbus/modbus_server.cpp)
target_link_libraries(binlight_drivers_modbus PUBLIC binlight_hal binlight_drivers_serial
                      PRIVATE binlight_drivers_net binlight_protocol PkgConfig::LIBMODBUS)

# SocketCAN raw sockets carrying the CAN framing of the robot protocol.
add_library(binlight_drivers_can STATIC can/can_socket.cpp)
target_link_libraries(binlight_drivers_can PUBLIC binlight_hal binlight_protocol)

# The replay camera: captures played back through the cell.
add_library(binlight_drivers_replay STATIC replay/replay_camera.cpp replay/replay_overlay.cpp)
target_link_libraries(binlight_drivers_replay PUBLIC binlight_hal binlight_capture PRIVATE opencv_core)

# GigE Vision and USB3 Vision cameras through Aravis 0.8.
add_library(binlight_drivers_aravis STATIC aravis/aravis_camera.cpp)
target_link_libraries(binlight_drivers_aravis PUBLIC binlight_hal PRIVATE PkgConfig::ARAVIS)

# Trigger, ready and advance lines on a GPIO chip through libgpiod 1.6, and
# the DLP projector stepped through its stored sequence by them. The
# sources are also compiled into the gpiod test, which links a stand-in for
# libgpiod (tests/support/gpiod_standin.cpp) instead.
set(BINLIGHT_GPIOD_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/gpiod/gpiod_lines.cpp
                           ${CMAKE_CURRENT_SOURCE_DIR}/gpiod/dlp_projector.cpp PARENT_SCOPE)
add_library(binlight_drivers_gpiod STATIC gpiod/gpiod_lines.cpp gpiod/dlp_projector.cpp)
target_link_libraries(binlight_drivers_gpiod PUBLIC binlight_hal PRIVATE PkgConfig::LIBGPIOD)
