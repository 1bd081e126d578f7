tearlab_add_test(test_contact
  SOURCES test_sdf.cpp test_tool.cpp test_dem_contact.cpp test_potentials.cpp
          test_broad_phase.cpp
  LIBS tearlab::contact OpenMP::OpenMP_CXX
  LABELS contact)
