// Deterministic paraphrases of benchmark instructions, to measure how a backend copes with wording beyond the
// task families' templates: word-level synonyms ("block" -> "cube", "zone" -> "area", "bowl" -> "cup",
// "letter" -> "character", "put" -> "place"),
// British spellings ("colour", "grey"), politeness prefixes and a final full stop, each chosen by a seeded
// random stream. Pure function, thread-safe.
#ifndef EXS2D_SERVICES_SUBTASK_GENERATOR_EVAL_PARAPHRASER_H_
#define EXS2D_SERVICES_SUBTASK_GENERATOR_EVAL_PARAPHRASER_H_

#include <cstdint>
#include <string>

namespace exs2d::subtask {

std::string Paraphrase(const std::string& instruction, uint64_t seed);

}  // namespace exs2d::subtask

#endif  // EXS2D_SERVICES_SUBTASK_GENERATOR_EVAL_PARAPHRASER_H_
