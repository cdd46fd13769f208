// Words for scene objects, shared by both backends so that every plan names objects the same way: the
// description a Subtask's ObjectRef carries ("red block", "letter E", "red E", "E hole") and the ObjectRef
// built from a scene object. Pure functions, thread-safe.
#ifndef EXS2D_SERVICES_SUBTASK_GENERATOR_OBJECT_REFS_H_
#define EXS2D_SERVICES_SUBTASK_GENERATOR_OBJECT_REFS_H_

#include <string>

#include "common/domain/scene.h"
#include "common/domain/subtask.h"

namespace exs2d::subtask {

// The label as the plans spell it: a single letter upper-case ("E"), a shape name lower-case ("plus"); a
// "letter " prefix is dropped ("letter e" -> "E").
std::string NormalizeLabel(const std::string& label);

// "red block", "blue bowl", "green zone", "red letter E", "red E" (kit piece), "E hole", "kit". Colour and
// label are left out when empty.
std::string DescribeObject(const domain::SceneObject& object);

// ObjectRef naming `object`: its id, category, colour, normalized label and DescribeObject().
domain::ObjectRef MakeObjectRef(const domain::SceneObject& object);

}  // namespace exs2d::subtask

#endif  // EXS2D_SERVICES_SUBTASK_GENERATOR_OBJECT_REFS_H_
