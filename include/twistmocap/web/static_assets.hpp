#pragma once
// The dashboard's page (src/web/app, bundled at build time by esbuild) embedded in the binary,
// so `twistmocap dashboard` serves it with no install tree and no network.
#include <span>
#include <string_view>

#include "twistmocap/web/ws_server.hpp"

namespace twistmocap::web {

struct StaticAsset {
  std::string_view path;          ///< "/index.html", "/app.js", …
  std::string_view content_type;
  std::string_view body;
};

/// Every embedded file (empty when the build had no app: TWISTMOCAP_DASHBOARD_APP=OFF).
std::span<const StaticAsset> embedded_assets();

/// GET/HEAD of an embedded file ("/" is /index.html) with a Content-Security-Policy that lets the
/// page talk only to this server; 404 otherwise, 405 for other methods.
HttpResponse serve_asset(const HttpRequest& request, std::span<const StaticAsset> assets);

}  // namespace twistmocap::web
