# proofs_check: the paper's statements checked against exact finite-CMDP solutions.
add_library(mice_proofs
  bound.cpp
  certify.cpp
  checks.cpp
  exact.cpp
  instance.cpp
  plots.cpp
  rational.cpp
  search.cpp
  suite.cpp
)
# Certificates (certify.cpp, rational.cpp): exact rationals on GMP (Boost.Multiprecision's
# gmp backend) and MPFR's directed rounding; Debian's libgmp-dev and libmpfr-dev.
find_library(MICE_GMP_LIBRARY gmp REQUIRED)
find_library(MICE_MPFR_LIBRARY mpfr REQUIRED)
find_path(MICE_MPFR_INCLUDE mpfr.h REQUIRED)
target_include_directories(mice_proofs PRIVATE ${MICE_MPFR_INCLUDE})
target_link_libraries(mice_proofs PUBLIC mice_cmdp ${MICE_GMP_LIBRARY}
                      PRIVATE mice_cmdp_learning mice_plot NLopt::nlopt ${MICE_MPFR_LIBRARY})
