imacatch_add_library(learning
  SOURCES file_io.cpp arm_stiffness.cpp cholesky_vector.cpp gmm.cpp gmr.cpp
          demonstrations.cpp synthetic_demonstrations.cpp stiffness_model.cpp
          learning_pipeline.cpp
  DEPS Eigen3::Eigen)
target_link_libraries(imacatch_learning PRIVATE nlohmann_json::nlohmann_json)
