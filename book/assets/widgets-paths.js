// Tell require.js where the ipywidgets HTML manager lives in this site.
//
// The manager's bundles (embed-amd.js) find their fonts relative to the require.js
// address of their own modules ("@jupyter-widgets/..."), which by default is resolved
// against the page's folder. Map those names onto the folder this script was served
// from, _static/html-manager/, so every page finds them, at any depth, on any host.
(function () {
  var here = document.currentScript.src.replace(/[^/]*$/, "");
  require.config({
    paths: {
      "@jupyter-widgets/html-manager/dist": here + "html-manager",
      "@jupyter-widgets": here + "html-manager",
    },
  });
})();
