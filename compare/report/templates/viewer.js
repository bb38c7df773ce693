/* The report's focus slider: plain JavaScript over the data embedded above (no network). */
(function () {
  "use strict";
  var data = JSON.parse(document.getElementById("lf-data").textContent);
  var img = document.getElementById("lf-frame");
  var slider = document.getElementById("lf-slider");
  var depth = document.getElementById("lf-depth");
  var caption = document.getElementById("lf-caption");
  var markers = document.querySelectorAll(".lf-marker");

  function show(i, button) {
    i = Math.max(0, Math.min(data.frames.length - 1, i | 0));
    slider.value = String(i);
    img.src = button && button.image ? button.image : data.frames[i];
    depth.textContent = "d = " + data.depths_mm[i].toFixed(2) + " mm";
    caption.textContent = button ? button.caption : "refocused";
    img.setAttribute("data-kind", button ? button.kind : "refocused");
    for (var k = 0; k < markers.length; k++) {
      var curve = data.curves[Number(markers[k].getAttribute("data-curve"))];
      var x = curve ? curve.x[i] : null;
      markers[k].style.visibility = x === null || x === undefined ? "hidden" : "visible";
      if (x !== null && x !== undefined) {
        markers[k].setAttribute("x1", x);
        markers[k].setAttribute("x2", x);
      }
    }
  }

  slider.addEventListener("input", function () { show(Number(slider.value), null); });
  var buttons = document.querySelectorAll(".lf-jump");
  for (var b = 0; b < buttons.length; b++) {
    buttons[b].addEventListener("click", function (ev) {
      var spec = data.buttons[Number(ev.currentTarget.getAttribute("data-button"))];
      show(spec.frame, spec);
    });
  }
  show(Number(slider.value), null);
})();
