# gmsh only in meso/mesh; CHOLMOD/UMFPACK only in meso/solver.
wovenform_library(wovenform_meso PUBLIC wovenform_common
                  PRIVATE wovenform_native_meso Gmsh::Gmsh SuiteSparse::CHOLMOD SuiteSparse::UMFPACK)
