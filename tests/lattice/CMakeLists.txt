tearlab_add_test(test_lattice
  SOURCES test_beam_bond.cpp test_dynamics.cpp
  LIBS tearlab::lattice
  LABELS lattice)
