foreach(sub go2 kinova teleop)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()

# The supervisor gate of drivers/common (header-only): freshness of supervisor.status on the caller's clock.
locomanip_add_gtest(drivers_supervisor_gate_test SOURCES supervisor_gate_test.cpp LIBS locomanip_ipc)
