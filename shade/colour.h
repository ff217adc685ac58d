#pragma once
// Display transforms through OpenColorIO: scene-linear pixels to a display encoding.
#include "core/image.h"

#include <memory>
#include <string>

namespace relief {

/// A loaded OpenColorIO config and where it came from; immutable, shared between threads
/// and jobs (a batch loads each config once: jobs/cache.h).
class ColourConfig;

struct ColourOptions {
    /// OCIO config file; empty uses $OCIO when set, else relief's built-in sRGB config
    /// (OCIO 2.1 has no built-in configs, so relief builds one in code).
    std::string config_path;
    std::string input_space;  ///< empty: the config's scene_linear role
    std::string display;      ///< empty: the config's default display
    std::string view;         ///< empty: the display's default view
    /// When set, this config is used and config_path / $OCIO are not read again.
    std::shared_ptr<const ColourConfig> loaded;
};

/// Loads the config `options` name (config_path, else $OCIO, else the built-in sRGB
/// config). Throws relief::Error naming the config when it cannot be read.
std::shared_ptr<const ColourConfig> load_colour_config(const ColourOptions& options);
/// Where the config came from ("built-in sRGB", "$OCIO=/path", a path).
std::string colour_config_source(const ColourConfig& config);
/// The identity `load_colour_config(options)` would load (config path or $OCIO value, or
/// "built-in"), for caches.
std::string colour_config_identity(const ColourOptions& options);

/// Converts the first three channels of a scene-linear image in place to display values
/// in [0,1]. Throws relief::Error naming the config on a bad config or colour space.
void apply_display_transform(Image& image, const ColourOptions& options = {});

/// Converts the first three channels of an image in place from colour space `from` to the
/// config's scene_linear role (colour textures: "sRGB" in the built-in config). Throws
/// relief::Error naming the config and the space when the config does not know it.
void convert_to_scene_linear(Image& image, const std::string& from, const ColourOptions& options = {});

/// Describes which config, display and view apply_display_transform would use.
std::string describe_display_transform(const ColourOptions& options = {});

}  // namespace relief
