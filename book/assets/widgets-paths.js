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

// The widget manager typesets widget labels through MathJax 2's API,
// MathJax.Hub.Queue(["Typeset", MathJax.Hub, element]); the book loads MathJax 3,
// which has no Hub, so every page with a slider threw "reading 'Queue'". Give MathJax 3
// that one call, mapped onto its own typesetPromise, once MathJax 3 is there (it
// replaces its config object when it loads, so the shim waits for the real one). The
// manager renders on the window's load event, after this script's handlers run.
(function () {
  function install() {
    var mathjax = window.MathJax;
    if (!mathjax || !mathjax.version || mathjax.Hub) return;
    mathjax.Hub = {
      Queue: function () {
        Array.prototype.forEach.call(arguments, function (job) {
          if (!Array.isArray(job) || job[0] !== "Typeset") return;
          var ready = (mathjax.startup && mathjax.startup.promise) || Promise.resolve();
          ready
            .then(function () {
              return mathjax.typesetPromise(job[2] ? [job[2]] : undefined);
            })
            .catch(function () {}); // a label that does not typeset stays plain text
        });
      },
    };
  }
  install();
  document.addEventListener("DOMContentLoaded", install);
  window.addEventListener("load", install);
})();
