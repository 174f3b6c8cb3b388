// Names of the shadow detector's pixel classes.
#include "probeless/shadow_types.hpp"

namespace probeless {

const char* to_string(ShadowPixelClass c) {
  switch (c) {
    case ShadowPixelClass::kUnchanged:
      return "unchanged";
    case ShadowPixelClass::kMoving:
      return "moving";
    case ShadowPixelClass::kUnusable:
      return "unusable";
    case ShadowPixelClass::kBrightened:
      return "brightened";
    case ShadowPixelClass::kGrey:
      return "grey";
    case ShadowPixelClass::kOffDirection:
      return "off_direction";
    case ShadowPixelClass::kIsolated:
      return "isolated";
    case ShadowPixelClass::kVerified:
      return "verified";
    case ShadowPixelClass::kOffRatio:
      return "off_ratio";
    case ShadowPixelClass::kPenumbra:
      return "penumbra";
    case ShadowPixelClass::kNoUmbra:
      return "no_umbra";
    case ShadowPixelClass::kNonLambertian:
      return "non_lambertian";
  }
  return "unknown";
}

}  // namespace probeless
