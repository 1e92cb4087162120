# HDF5 is used only by common's file code; zlib only by the PNG writer; cairo by its text.
wovenform_library(wovenform_common PRIVATE HDF5::HDF5 ZLIB::ZLIB Cairo::Cairo)
if(WOVENFORM_MPI)
  target_link_libraries(wovenform_common PRIVATE MPI::MPI_C)
  target_compile_definitions(wovenform_common PRIVATE WOVENFORM_HAVE_MPI=1)
endif()
target_compile_definitions(wovenform_common PRIVATE WOVENFORM_DATA_FROM_BIN="${WOVENFORM_DATA_FROM_BIN}")
