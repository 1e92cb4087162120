# One test executable per source folder; every .cpp in the folder is part of it, with
# support/private_tmpdir.cpp (a temp dir per test process, so that ctest -j runs tests at once).
include(GoogleTest)
foreach(part common meso macro pipelines)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/*.cpp)
  if(sources)
    add_executable(test_${part} ${sources} ${CMAKE_CURRENT_SOURCE_DIR}/support/private_tmpdir.cpp)
    target_link_libraries(test_${part} PRIVATE wovenform_pipelines GTest::gtest_main wovenform_warnings)
    target_compile_definitions(test_${part} PRIVATE
      WOVENFORM_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
      WOVENFORM_BINARY="$<TARGET_FILE:wovenform>")
    if(WOVENFORM_MPI)
      target_compile_definitions(test_${part} PRIVATE WOVENFORM_MPIEXEC="${MPIEXEC_EXECUTABLE}")
    endif()
    add_dependencies(test_${part} wovenform)
    gtest_discover_tests(test_${part} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 1200)
  endif()
endforeach()

# `cmake --install` into a scratch prefix and the installed binary run on the installed data.
add_test(NAME Install.InstalledBinaryUsesTheInstalledData
         COMMAND ${CMAKE_COMMAND} -DBUILD=${CMAKE_BINARY_DIR}
                 -DPREFIX=${CMAKE_CURRENT_BINARY_DIR}/install_check -P
                 ${CMAKE_CURRENT_SOURCE_DIR}/install/check_install.cmake)
set_tests_properties(Install.InstalledBinaryUsesTheInstalledData PROPERTIES TIMEOUT 300)
