# HDF5 is used only by common's file code.
wovenform_library(wovenform_common PRIVATE HDF5::HDF5)
