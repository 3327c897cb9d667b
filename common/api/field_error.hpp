#pragma once
// One bad field of a document the service was given: where (a JSON pointer) and what is wrong.
#include <string>

namespace adh::api {

struct FieldError {
  std::string pointer;  // RFC 6901 JSON pointer of the offending field, "" for the document
  std::string message;  // what is wrong and the allowed range
};

}  // namespace adh::api
