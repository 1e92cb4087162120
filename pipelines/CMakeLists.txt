# The subcommands live in a library so tests can call them; main.cpp only dispatches.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/compare/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/identify/*.cpp)
list(REMOVE_ITEM sources ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(wovenform_pipelines STATIC ${sources})
# NLopt (identify/: LN_BOBYQA): Debian's libnlopt-cxx-dev ships a CMake config (NLopt::nlopt_cxx);
# libnlopt-dev's config of the same name (NLopt::nlopt, the C library) also serves nlopt.hpp,
# which is header-only over the C API.
find_package(NLopt 2.4 CONFIG REQUIRED)
if(TARGET NLopt::nlopt_cxx)
  set(wovenform_nlopt NLopt::nlopt_cxx)
else()
  set(wovenform_nlopt NLopt::nlopt)
endif()
target_link_libraries(wovenform_pipelines PUBLIC wovenform_common wovenform_meso wovenform_macro CLI11::CLI11
                      PRIVATE wovenform_warnings ${wovenform_nlopt})
add_executable(wovenform main.cpp)
target_link_libraries(wovenform PRIVATE wovenform_pipelines wovenform_warnings)
# `cmake --install build [--prefix P]`: the binary in P/bin, the data (schemas, default tables,
# scenes, weaves, experiments) in P/share/wovenform/data, where the installed binary looks first
# (common/config.cpp, data_dir).
install(TARGETS wovenform RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/data/ DESTINATION ${WOVENFORM_INSTALL_DATADIR}
        PATTERN readme EXCLUDE PATTERN "*.py" EXCLUDE)

if(WOVENFORM_BENCHMARKS)
  find_package(benchmark REQUIRED)
  file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/benchmarks/*.cpp)
  if(bench_sources)
    add_executable(wovenform_bench ${bench_sources})
    target_link_libraries(wovenform_bench PRIVATE wovenform_pipelines benchmark::benchmark_main wovenform_warnings wovenform_native)
  endif()
endif()
