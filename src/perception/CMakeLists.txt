find_package(PNG REQUIRED)
imacatch_add_library(perception
  SOURCES event_reader.cpp reader_evt2.cpp reader_evt3.cpp reader_dat.cpp reader_yarp.cpp reader_text.cpp
          event_writer.cpp eros.cpp ring_template.cpp puck.cpp puck_pipeline.cpp
          event_camera_model.cpp scene_projection.cpp synthetic_recording.cpp calibration.cpp png_image.cpp
          event_file_size.cpp stereo_fusion.cpp
  DEPS Eigen3::Eigen Threads::Threads PNG::PNG)
