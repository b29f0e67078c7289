// A linked GLSL program from vertex and fragment sources; compile and link failures throw
// with the driver's log and the program's name, so a shader bug says where it is.
#pragma once
#include <string>
#include "gl.hpp"

namespace penumbra {

class GlProgram {
 public:
  GlProgram(std::string name, const char* vertex_source, const char* fragment_source);
  ~GlProgram();
  GlProgram(const GlProgram&) = delete;
  GlProgram& operator=(const GlProgram&) = delete;

  void use() const { glUseProgram(id_); }
  /// The uniform's location; throws if the program has no such active uniform (a typo
  /// in a name must not silently draw with defaults).
  GLint uniform(const char* name) const;
  GLuint id() const { return id_; }

 private:
  std::string name_;
  GLuint id_ = 0;
};

}  // namespace penumbra
