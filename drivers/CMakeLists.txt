# Hardware drivers: each subfolder is one robot or operator interface (go2: Unitree SDK2 DDS; kinova: the arm's CAN bus;
# teleop: the operator's joystick, the Go2 wireless remote or a keyframe script, into `reference`).
foreach(sub go2 kinova teleop)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
