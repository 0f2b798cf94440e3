# tests/fuzz: libFuzzer targets for the parsers of untrusted bytes (issue #20, point 4; README.md here).
#
# Reached through tests/CMakeLists.txt, which adds tests/<child> when <child> is in LOCOMANIP_COMPONENTS: a fuzz
# build lists "fuzz" there (tools/fuzz.sh does), an ordinary build never sees this folder. With
# -DLOCOMANIP_FUZZ=ON (clang only) every locomanip target of the build is compiled with
# -fsanitize=fuzzer-no-link,address,undefined (through locomanip_defaults, which they all link) and the fuzz
# targets with -fsanitize=fuzzer,address,undefined. Use a build directory of its own (build-fuzz/).
option(LOCOMANIP_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; instruments every locomanip target)" OFF)
if(NOT LOCOMANIP_FUZZ)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang" OR NOT CMAKE_C_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "LOCOMANIP_FUZZ=ON needs clang for C and C++ (libFuzzer): CC=clang-14 CXX=clang++-14, "
                      "or tools/fuzz.sh build")
endif()
if(LOCOMANIP_SANITIZE STREQUAL "thread")
  message(FATAL_ERROR "LOCOMANIP_FUZZ=ON uses AddressSanitizer: it cannot be combined with LOCOMANIP_SANITIZE=thread")
endif()

set(LOCOMANIP_FUZZ_SANITIZERS "address,undefined" CACHE STRING "Sanitizers of the fuzz build, with fuzzer(-no-link)")
# Every UBSan finding aborts (libFuzzer then saves the input); frame pointers for the stacks.
set(fuzz_common_flags -fno-omit-frame-pointer -fno-sanitize-recover=all)
# Interface properties are evaluated at generation time, so this reaches the libraries defined before this folder.
target_compile_options(locomanip_defaults INTERFACE -fsanitize=fuzzer-no-link,${LOCOMANIP_FUZZ_SANITIZERS}
                       ${fuzz_common_flags})
target_link_options(locomanip_defaults INTERFACE -fsanitize=${LOCOMANIP_FUZZ_SANITIZERS})

set(fuzz_out ${CMAKE_BINARY_DIR}/fuzz)

# locomanip_add_fuzzer(<name> SOURCES a.cpp ... LIBS lib ...)
function(locomanip_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS})
  locomanip_target_defaults(${name})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${fuzz_out})
  set_property(GLOBAL APPEND PROPERTY LOCOMANIP_FUZZ_TARGETS ${name})
endfunction()

# 1. Go2 LowCmd / LowState: IDL struct (memory or CDR through Cyclone DDS) -> FromIdl -> CheckFrame.
locomanip_add_fuzzer(fuzz_go2_frame SOURCES go2_frame_fuzz.cpp LIBS locomanip_go2_wire)
# 2. Kinova CAN codec: Decode, and Encode / Decode round trip.
locomanip_add_fuzzer(fuzz_kinova_codec SOURCES kinova_codec_fuzz.cpp LIBS locomanip_kinova_can)
# 3. YAML loaders. The deployment loader and the scenario loader are compiled in from their sources: their
#    libraries (locomanip_supervisor, locomanip_sim) would bring the supervisor and MuJoCo for one file each.
locomanip_add_fuzzer(fuzz_deployment_config
  SOURCES deployment_config_fuzz.cpp ${PROJECT_SOURCE_DIR}/daemon/supervisor/deployment_config.cpp
  LIBS locomanip_config)
locomanip_add_fuzzer(fuzz_scenario SOURCES scenario_fuzz.cpp ${PROJECT_SOURCE_DIR}/tools/sim/scenario.cpp
  LIBS locomanip_config)
locomanip_add_fuzzer(fuzz_world_spec SOURCES world_spec_fuzz.cpp LIBS locomanip_config)
# 4. MCAP reader on damaged files.
locomanip_add_fuzzer(fuzz_mcap_reader SOURCES mcap_reader_fuzz.cpp LIBS locomanip_record)
# 5. JSON readers (nlohmann-json through record/json.hpp): a recorded message (ParseJson + DecodeJson), the
#    campaign programs' summaries and .jsonl files.
locomanip_add_fuzzer(fuzz_message_codec SOURCES message_codec_fuzz.cpp LIBS locomanip_record)
if(TARGET locomanip_bench_robustness)  # LOCOMANIP_BUILD_BENCH
  locomanip_add_fuzzer(fuzz_campaign_json SOURCES campaign_json_fuzz.cpp LIBS locomanip_bench_robustness)
endif()

# The binary seeds of tests/fuzz/corpus (tools/fuzz.sh seeds): an ordinary program built with the same writers.
add_executable(fuzz_seed_gen seed_gen.cpp)
target_include_directories(fuzz_seed_gen PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(fuzz_seed_gen PRIVATE locomanip_go2_wire locomanip_kinova_can locomanip_record)
locomanip_target_defaults(fuzz_seed_gen)
set_target_properties(fuzz_seed_gen PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${fuzz_out})

get_property(all_fuzzers GLOBAL PROPERTY LOCOMANIP_FUZZ_TARGETS)
add_custom_target(locomanip_fuzzers DEPENDS ${all_fuzzers} fuzz_seed_gen)
