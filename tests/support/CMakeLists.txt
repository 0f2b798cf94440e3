# Shared test helpers, linked into every test binary as object files (so the global operator new replacement
# and the environment set-up are always present): the allocation guard and the test environment.
add_library(locomanip_test_support OBJECT alloc_guard.cpp test_environment.cpp)
# The repository root too: dds_domain.hpp includes tools/common/dds_domain_lock.hpp (header-only).
target_include_directories(locomanip_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR})
target_link_libraries(locomanip_test_support PUBLIC GTest::gtest)
target_compile_definitions(locomanip_test_support PRIVATE LOCOMANIP_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
                           LOCOMANIP_SOURCE_DIR="${CMAKE_SOURCE_DIR}" LOCOMANIP_TEST_DIR="${CMAKE_BINARY_DIR}/tests")
locomanip_target_defaults(locomanip_test_support)

# The guard's self-test: it sees an Eigen dynamic temporary and every function of the C allocator.
locomanip_add_gtest(alloc_guard_test SOURCES alloc_guard_test.cpp LIBS Eigen3::Eigen)
