gausshand_add_module(core
  SOURCES status.cc rotation.cc file_util.cc shipped_models.cc statistics.cc assignment.cc
  DEPS Eigen3::Eigen)
target_compile_definitions(gausshand_core PRIVATE
    GAUSSHAND_SOURCE_MODELS_DIR="${GAUSSHAND_SOURCE_MODELS_DIR}"
    GAUSSHAND_INSTALL_MODELS_DIR="${GAUSSHAND_INSTALL_MODELS_DIR}")
