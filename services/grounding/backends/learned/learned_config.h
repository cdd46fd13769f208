// Configuration of the learned grounding backend (learned_grounder.h), kept free of libtorch so the service's
// config code does not compile against it.
#ifndef EXS2D_SERVICES_GROUNDING_BACKENDS_LEARNED_LEARNED_CONFIG_H_
#define EXS2D_SERVICES_GROUNDING_BACKENDS_LEARNED_LEARNED_CONFIG_H_

#include <string>

#include "services/grounding/backends/classical/classical_config.h"

namespace exs2d::grounding::learned {

struct LearnedConfig {
  std::string model_path;           // The model file (model_file.h); relative paths as given (cwd).
  ClassicalConfig detection;        // The detection/mask stage.
  int threads = 1;                  // libtorch intra-op threads per forward pass (the service has workers).
  double fixed_mask_size_m = 0.08;  // MaskMode::kFixed square side.
  double refine_crop_size_m = 0.12; // Refinement segment box side.
};

}  // namespace exs2d::grounding::learned

#endif  // EXS2D_SERVICES_GROUNDING_BACKENDS_LEARNED_LEARNED_CONFIG_H_
