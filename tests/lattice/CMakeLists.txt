tearlab_add_test(test_lattice
  SOURCES test_beam_bond.cpp test_bond_block.cpp test_dynamics.cpp test_calibration.cpp test_toughness.cpp test_checkpoint.cpp test_guards.cpp
  LIBS tearlab::lattice
  LABELS lattice)
