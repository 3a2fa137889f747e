# The C++ client examples: each links engram_client alone (no PCL, no
# Eigen), as a robot's own node would. tests/clients_python runs them
# against a live engramd.
foreach(example teach_from_folder batch_import clear_table)
  add_executable(engram_example_${example} ${example}.cc)
  engram_target_options(engram_example_${example} PCH none)
  target_link_libraries(engram_example_${example} PRIVATE engram_client)
endforeach()
