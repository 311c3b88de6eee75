// TWISTMOCAP_DASHBOARD_APP=OFF: a binary without the page (the server answers 404 with the reason).
#include "twistmocap/web/static_assets.hpp"

namespace twistmocap::web {
std::span<const StaticAsset> embedded_assets() { return {}; }
}  // namespace twistmocap::web
