# ttb::ensemble — study files, scheduling (OpenMP/MPI), statistics, export, the command line.
file(GLOB TTB_ENSEMBLE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM TTB_ENSEMBLE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(ttb_ensemble STATIC ${TTB_ENSEMBLE_SOURCES})
target_include_directories(ttb_ensemble PUBLIC ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(ttb_ensemble PUBLIC ttb::irregularity ttb::kernels OpenMP::OpenMP_CXX ttb_hdf5
                      tomlplusplus::tomlplusplus CLI11::CLI11 fmt::fmt spdlog::spdlog
                      PRIVATE ttb_warnings)
if(MPI_CXX_FOUND)
  target_link_libraries(ttb_ensemble PUBLIC MPI::MPI_CXX)
  target_compile_definitions(ttb_ensemble PUBLIC TTB_HAVE_MPI=1)
endif()
# Where the plotting scripts live, so `ttb` can call them from any working directory.
target_compile_definitions(ttb_ensemble PRIVATE TTB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_library(ttb::ensemble ALIAS ttb_ensemble)

add_executable(ttb ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
target_link_libraries(ttb PRIVATE ttb::ensemble ttb_warnings)
set_target_properties(ttb PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# libFuzzer coverage (fuzz/, TTB_BUILD_FUZZ): only the study reader and the fuzz target carry
# -fsanitize=fuzzer-no-link. Instrumenting the whole project made every passage of the sanitizer
# test suite ~2x slower (the step loop's edges counted), for coverage the fuzzer cannot use: it
# only calls parse_study. One clang build then serves both the sanitized suite and the fuzzer.
if(TTB_BUILD_FUZZ)
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/study.cpp PROPERTIES COMPILE_OPTIONS
                              -fsanitize=fuzzer-no-link)
endif()
