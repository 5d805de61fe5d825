imacatch_add_test(test_perception_formats SOURCES test_formats.cpp test_format_faults.cpp
  DEPS imacatch_perception TIMEOUT 60)
imacatch_add_test(test_perception_tracking SOURCES test_tracking.cpp DEPS imacatch_perception TIMEOUT 120)
