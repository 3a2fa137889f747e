# Every *_test.cc here joins perception_tests.
file(GLOB ENGRAM_PERCEPTION_TESTS CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
engram_test(perception_tests
  SOURCES ${ENGRAM_PERCEPTION_TESTS} ../testing/scene_sequences.cc
  LIBS engram_perception engram_synthetic engram_datagen)
