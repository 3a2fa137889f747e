engram_test(perception_tests
  SOURCES good_test.cc table_good_test.cc degenerate_test.cc cloud_io_test.cc
          real_views_test.cc baselines_test.cc
  LIBS engram_perception engram_synthetic)
