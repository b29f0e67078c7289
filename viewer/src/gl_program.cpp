#include "gl_program.hpp"

#include <stdexcept>
#include <vector>

namespace penumbra {
namespace {

std::string shader_log(GLuint shader) {
  GLint n = 0;
  glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &n);
  std::vector<char> log(size_t(std::max(n, 1)), '\0');
  glGetShaderInfoLog(shader, n, nullptr, log.data());
  return log.data();
}

std::string program_log(GLuint program) {
  GLint n = 0;
  glGetProgramiv(program, GL_INFO_LOG_LENGTH, &n);
  std::vector<char> log(size_t(std::max(n, 1)), '\0');
  glGetProgramInfoLog(program, n, nullptr, log.data());
  return log.data();
}

GLuint compile(const std::string& name, GLenum type, const char* source) {
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &source, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    const std::string log = shader_log(s);
    glDeleteShader(s);
    throw std::runtime_error("OpenGL: " + name + ": " + (type == GL_VERTEX_SHADER ? "vertex" : "fragment") +
                             " shader does not compile:\n" + log);
  }
  return s;
}

}  // namespace

GlProgram::GlProgram(std::string name, const char* vs, const char* fs) : name_(std::move(name)) {
  const GLuint v = compile(name_, GL_VERTEX_SHADER, vs);
  GLuint f = 0;
  try {
    f = compile(name_, GL_FRAGMENT_SHADER, fs);
  } catch (...) {
    glDeleteShader(v);
    throw;
  }
  id_ = glCreateProgram();
  glAttachShader(id_, v);
  glAttachShader(id_, f);
  glLinkProgram(id_);
  // The program keeps the compiled code; the shader objects are no longer needed.
  glDetachShader(id_, v);
  glDetachShader(id_, f);
  glDeleteShader(v);
  glDeleteShader(f);
  GLint ok = 0;
  glGetProgramiv(id_, GL_LINK_STATUS, &ok);
  if (!ok) {
    const std::string log = program_log(id_);
    glDeleteProgram(id_);
    throw std::runtime_error("OpenGL: " + name_ + ": program does not link:\n" + log);
  }
}

GlProgram::~GlProgram() { glDeleteProgram(id_); }

GLint GlProgram::uniform(const char* name) const {
  const GLint loc = glGetUniformLocation(id_, name);
  if (loc < 0) throw std::runtime_error("OpenGL: " + name_ + ": no active uniform '" + name + "'");
  return loc;
}

}  // namespace penumbra
