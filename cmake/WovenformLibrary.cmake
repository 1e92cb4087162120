# wovenform_library(NAME [PUBLIC deps...] [PRIVATE deps...]): one static library per source folder,
# made of every .cpp below the folder (add files, not CMake lines).
function(wovenform_library name)
  cmake_parse_arguments(arg "" "" "PUBLIC;PRIVATE" ${ARGN})
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  add_library(${name} STATIC ${sources} ${PROJECT_SOURCE_DIR}/cmake/empty.cpp)
  target_link_libraries(${name} PUBLIC wovenform_includes Eigen3::Eigen nlohmann_json::nlohmann_json
                        OpenMP::OpenMP_CXX ${arg_PUBLIC} PRIVATE wovenform_warnings ${arg_PRIVATE})
endfunction()
