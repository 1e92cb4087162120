# HDF5 is used only by common's file code; zlib only by the PNG writer.
wovenform_library(wovenform_common PRIVATE HDF5::HDF5 ZLIB::ZLIB)
