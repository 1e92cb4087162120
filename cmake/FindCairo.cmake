# Finds cairo (Debian 12 libcairo2-dev ships pkg-config data but no CMake config). Defines
# Cairo::Cairo. Its text goes through fontconfig: the fonts come from fonts-dejavu-core.
find_path(Cairo_INCLUDE_DIR cairo.h PATH_SUFFIXES cairo)
find_library(Cairo_LIBRARY cairo)
if(Cairo_INCLUDE_DIR AND EXISTS ${Cairo_INCLUDE_DIR}/cairo-version.h)
  file(STRINGS ${Cairo_INCLUDE_DIR}/cairo-version.h _v REGEX "#define CAIRO_VERSION_(MAJOR|MINOR|MICRO) ")
  string(REGEX MATCHALL "[0-9]+" _v "${_v}")
  string(REPLACE ";" "." Cairo_VERSION "${_v}")
endif()
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(Cairo REQUIRED_VARS Cairo_LIBRARY Cairo_INCLUDE_DIR VERSION_VAR Cairo_VERSION)
if(Cairo_FOUND AND NOT TARGET Cairo::Cairo)
  add_library(Cairo::Cairo UNKNOWN IMPORTED)
  set_target_properties(Cairo::Cairo PROPERTIES IMPORTED_LOCATION ${Cairo_LIBRARY}
    INTERFACE_INCLUDE_DIRECTORIES ${Cairo_INCLUDE_DIR})
endif()
mark_as_advanced(Cairo_INCLUDE_DIR Cairo_LIBRARY)
