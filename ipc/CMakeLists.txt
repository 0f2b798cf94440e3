# ipc: fixed-layout messages and lock-free shared-memory channels (see README.md and DESIGN.md).
add_library(locomanip_ipc STATIC src/segment.cpp src/futex.cpp src/names.cpp src/channel_peek.cpp src/estop_latch.cpp)
add_library(locomanip::ipc ALIAS locomanip_ipc)
# Headers are included as "ipc/<name>.hpp" from the repository root.
target_include_directories(locomanip_ipc PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(locomanip_ipc PUBLIC Threads::Threads rt)
locomanip_target_defaults(locomanip_ipc)
