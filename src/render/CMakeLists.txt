if(NOT IMACATCH_WITH_MUJOCO)
  return()
endif()
# Offscreen rendering (issue 7): OSMesa OpenGL context, MuJoCo's offscreen framebuffer, replay of
# a trial log, MP4 through ffmpeg, snapshot strips.
find_library(IMACATCH_OSMESA_LIBRARY NAMES OSMesa REQUIRED)
find_path(IMACATCH_OSMESA_INCLUDE GL/osmesa.h REQUIRED)
imacatch_add_library(render
  SOURCES renderer.cpp replay.cpp video_encoder.cpp
  DEPS mujoco::mujoco ${IMACATCH_OSMESA_LIBRARY} imacatch_sim imacatch_metrics imacatch_perception)
target_include_directories(imacatch_render SYSTEM PRIVATE ${IMACATCH_OSMESA_INCLUDE})
