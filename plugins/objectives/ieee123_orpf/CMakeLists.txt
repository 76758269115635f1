# The IEEE 123 ORPF objective. Its network files go to <build>/share/cicada/ieee123 and, installed,
# to <prefix>/share/cicada/ieee123: the plugin looks there (../../../share/cicada/ieee123 from its
# own .so) unless a config gives data_dir.
cicada_add_plugin(ieee123_orpf SOURCES ieee123_orpf.cpp LIBRARIES cicada::numerics Boost::filesystem ${CMAKE_DL_LIBS})
set(ieee123_data buses.csv branches.csv regulators.csv capacitors.csv pvs.csv scenarios.csv
    voltage_profile_reference.csv README.md)
foreach(f ${ieee123_data})
  configure_file(data/${f} ${CMAKE_BINARY_DIR}/share/cicada/ieee123/${f} COPYONLY)
  install(FILES data/${f} DESTINATION ${CMAKE_INSTALL_DATADIR}/cicada/ieee123)
endforeach()
