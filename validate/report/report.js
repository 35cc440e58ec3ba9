// aakd report page (inlined into every report by validate/report/report_html.cpp; data schema: docs/report.md).
// The page draws what the C++ side computed: body placements per frame, series, envelopes. No kinematics here.
// #status reports the outcome for people and for the browser test: data-state (loading | ready | error),
// data-errors (console errors and uncaught exceptions), data-charts, data-scene-pixels, data-time.
(function () {
  'use strict';

  const statusEl = document.getElementById('status');
  const errors = [];
  const originalConsoleError = console.error.bind(console);
  console.error = function (...args) { errors.push(args.map(String).join(' ')); originalConsoleError(...args); };
  window.addEventListener('error', (e) => { errors.push(String(e.message)); fail(String(e.message)); });

  function fail(message) {
    statusEl.dataset.state = 'error';
    statusEl.dataset.errors = String(errors.length);
    statusEl.textContent = 'The report could not be drawn: ' + message;
    document.body.prepend(statusEl);
  }

  // Colours per trajectory (first: the URDF's own colours; others tinted), and per series.
  const TRAJ_COLOURS = ['#1f5fa8', '#d1495b', '#2a9d8f', '#8f5fbf', '#e9a23b'];
  const AXIS_COLOURS = ['#d1495b', '#2a9d8f', '#1f5fa8'];
  const CONTACT_COLOURS = ['#1f5fa8', '#6fa8dc', '#d1495b', '#f0a3ab', '#2a9d8f', '#8f5fbf'];
  const PHASE_COLOURS = ['rgba(31,95,168,0.07)', 'rgba(233,162,59,0.13)', 'rgba(42,157,143,0.10)', 'rgba(143,95,191,0.09)',
                         'rgba(209,73,91,0.08)'];
  const FORCE_SCALE_M_PER_N = 0.0015;  // arrow length per newton in the replay
  const MIN_DRAWN_FORCE_N = 1;
  const SPEEDS = [0.05, 0.1, 0.25, 0.5, 1];

  let data;
  try {
    data = JSON.parse(document.getElementById('aakd-data').textContent);
  } catch (e) {
    fail('the embedded data is not valid JSON (' + e.message + ')');
    return;
  }
  if (typeof THREE === 'undefined' || typeof Chart === 'undefined') {
    fail('a drawing library (three.js or Chart.js) did not load');
    return;
  }

  const el = (tag, attrs, ...children) => {
    const node = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) {
      if (k === 'class') node.className = v; else if (k === 'text') node.textContent = v; else node.setAttribute(k, v);
    }
    for (const c of children) node.append(c);
    return node;
  };
  const fmt = (x, digits = 3) => (x === null || x === undefined || Number.isNaN(x)) ? '—' : Number(x).toFixed(digits);
  const trajs = data.trajectories;
  const tMin = Math.min(...trajs.map((t) => t.t0));
  const tMax = Math.max(...trajs.map((t) => t.t1));
  const main = trajs[0];

  // ---------------------------------------------------------------- header
  function buildHeader() {
    document.title = data.title;
    const header = el('header', {});
    header.append(el('h1', {text: data.title}));
    const r = data.robot;
    header.append(el('div', {class: 'sub', text: 'robot ' + r.name + ' (hash ' + r.hash.slice(0, 12) + ', ' +
      fmt(r.mass_kg, 2) + ' kg, ' + r.joints.length + ' joints) · terrain: floor at ' + fmt(data.terrain.ground_height, 3) +
      ' m, μ = ' + data.terrain.friction + (data.terrain.boxes.length ? ', ' + data.terrain.boxes.length + ' boxes' : '')}));

    const table = el('table', {class: 'summary'});
    const head = el('tr', {});
    for (const h of ['trajectory', 'kind', 'samples', 'time (s)', 'phases', 'producer', 'solver', 'envelope check',
                     'min bus voltage', 'peak friction-cone use']) head.append(el('th', {text: h}));
    table.append(head);
    trajs.forEach((t, i) => {
      const row = el('tr', {});
      const name = el('td', {});
      name.append(el('span', {class: 'swatch', style: 'background:' + TRAJ_COLOURS[i % TRAJ_COLOURS.length]}), t.label);
      row.append(name);
      const kind = el('td', {text: t.kind});
      if (!t.complete) kind.append(el('div', {class: 'warn', text: 'incomplete: the writer did not finish'}));
      row.append(kind);
      row.append(el('td', {text: String(t.samples)}));
      row.append(el('td', {text: fmt(t.t0, 3) + ' – ' + fmt(t.t1, 3)}));
      row.append(el('td', {text: t.phase_spans.map((p) => p.name).join(' → ')}));
      row.append(el('td', {text: t.producer + (t.created_utc ? ' · ' + t.created_utc : '')}));
      const stats = Object.entries(t.solver.statistics).map(([k, v]) => k + ' ' + (+v.toPrecision(4)));
      row.append(el('td', {text: (t.solver.status || '—') + (stats.length ? ' · ' + stats.join(', ') : '')}));
      const c = t.check;
      const check = el('td', {});
      if (!c.has_envelope) {
        check.append(el('span', {class: 'warn', text: 'no envelope (no actuator model or no rates/torques)'}));
      } else if (c.samples_outside_envelope > 0) {
        check.append(el('span', {class: 'bad', text: c.samples_outside_envelope + ' joint samples outside'}),
                     ' · worst ' + c.worst_joint + ' ' + fmt(c.worst_margin_Nm, 2) + ' N·m');
      } else {
        check.append(el('span', {class: 'ok', text: 'inside'}),
                     ' · smallest margin ' + fmt(c.worst_margin_Nm, 2) + ' N·m (' + c.worst_joint + ')');
      }
      row.append(check);
      row.append(el('td', {text: c.min_bus_voltage_V !== undefined ? fmt(c.min_bus_voltage_V, 2) + ' V (' +
                                   t.series.bus_voltage_source + ')' : '—'}));
      row.append(el('td', {text: c.peak_cone_usage !== undefined ? fmt(100 * c.peak_cone_usage, 1) + ' %' : '—'}));
      table.append(row);
    });
    header.append(table);
    if (data.validation.length) {
      const v = el('table', {class: 'summary'});
      v.append(el('tr', {}, el('th', {text: 'aakd validate'}), el('th', {text: ''})));
      for (const [k, val] of data.validation) v.append(el('tr', {}, el('td', {text: k}), el('td', {text: val})));
      header.append(v);
    }
    document.body.prepend(header);
  }

  // ---------------------------------------------------------------- time
  const clock = {t: tMin, playing: false, speed: 0.25, listeners: []};
  function setTime(t) {
    clock.t = Math.min(Math.max(t, tMin), tMax);
    for (const f of clock.listeners) f(clock.t);
  }
  function frameAt(frames, t) {  // last frame whose time is ≤ t (binary search)
    const ts = frames.t;
    if (t <= ts[0]) return 0;
    let lo = 0, hi = ts.length - 1;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (ts[mid] <= t) lo = mid; else hi = mid - 1;
    }
    return lo;
  }
  function phaseAt(traj, t) {
    for (const p of traj.phase_spans) if (t >= p.t0 && t < p.t1) return p.name;
    return traj.phase_spans[traj.phase_spans.length - 1].name;
  }

  // ---------------------------------------------------------------- 3D replay
  const scene3d = {};
  function buildScene(container) {
    const canvas = el('canvas', {id: 'scene'});
    container.append(canvas);
    let renderer;
    try {
      renderer = new THREE.WebGLRenderer({canvas, antialias: true, preserveDrawingBuffer: true});
    } catch (e) {
      throw new Error('WebGL is not available in this browser (' + e.message + ')');
    }
    renderer.setPixelRatio(window.devicePixelRatio || 1);
    const scene = new THREE.Scene();
    const background = new THREE.Color(0xe9eef2);
    scene.background = background;
    const camera = new THREE.PerspectiveCamera(40, 16 / 10, 0.02, 50);
    camera.up.set(0, 0, 1);
    scene.add(new THREE.HemisphereLight(0xffffff, 0x8090a0, 0.75));
    const sun = new THREE.DirectionalLight(0xffffff, 0.6);
    sun.position.set(2, -3, 4);
    scene.add(sun);

    // Terrain: the floor and boxes.
    const ground = data.terrain.ground_height;
    const floor = new THREE.Mesh(new THREE.PlaneGeometry(8, 8),
                                 new THREE.MeshLambertMaterial({color: 0xcfd6dc, side: THREE.DoubleSide}));
    floor.position.z = ground - 0.001;
    scene.add(floor);
    const grid = new THREE.GridHelper(8, 40, 0x8a96a3, 0xb2bcc6);
    grid.rotation.x = Math.PI / 2;
    grid.position.z = ground;
    scene.add(grid);
    const environment = [floor, grid];
    for (const b of data.terrain.boxes) {
      const box = new THREE.Mesh(new THREE.BoxGeometry(b.size[0], b.size[1], b.size[2]),
                                 new THREE.MeshLambertMaterial({color: 0xa58d6f}));
      box.position.set(b.center[0], b.center[1], b.center[2]);
      box.rotation.z = b.yaw;
      scene.add(box);
      environment.push(box);
    }

    const robots = trajs.map((t, i) => buildRobot(scene, i));
    const robotObjects = robots.map((r) => r.root);
    // Initial view: from the front-left, looking at the middle of the motion.
    const mid = main.frames.com[Math.floor(main.frames.com.length / 2)];
    const controls = new THREE.OrbitControls(camera, canvas);
    controls.target.set(mid[0], mid[1], Math.max(mid[2], ground + 0.3));
    camera.position.set(mid[0] + 0.7, mid[1] - 2.4, mid[2] + 0.5);  // mostly from the side: flips turn about y
    controls.update();

    function resize() {
      const w = canvas.clientWidth, h = canvas.clientHeight;
      if (canvas.width !== Math.floor(w * renderer.getPixelRatio()) || canvas.height !== Math.floor(h * renderer.getPixelRatio())) {
        renderer.setSize(w, h, false);
        camera.aspect = w / h;
        camera.updateProjectionMatrix();
      }
    }
    function render() {
      resize();
      renderer.render(scene, camera);
    }
    controls.addEventListener('change', render);
    window.addEventListener('resize', render);
    clock.listeners.push((t) => { robots.forEach((r) => r.update(t)); render(); });

    // Pixels the robots cover: the scene drawn with only the robots, against the background colour.
    function robotPixels() {
      environment.forEach((o) => { o.visible = false; });
      render();
      const gl = renderer.getContext();
      const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
      const pixels = new Uint8Array(4 * w * h);
      gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
      const bg = [background.r * 255, background.g * 255, background.b * 255];
      let count = 0;
      for (let i = 0; i < pixels.length; i += 4) {
        if (Math.abs(pixels[i] - bg[0]) + Math.abs(pixels[i + 1] - bg[1]) + Math.abs(pixels[i + 2] - bg[2]) > 24) ++count;
      }
      environment.forEach((o) => { o.visible = true; });
      render();
      return count;
    }
    Object.assign(scene3d, {render, robotPixels, robots, robotObjects});
  }

  function buildRobot(scene, index) {
    const traj = trajs[index];
    const frames = traj.frames;
    const tint = new THREE.Color(TRAJ_COLOURS[index % TRAJ_COLOURS.length]);
    const ghost = index > 0;
    const root = new THREE.Group();
    scene.add(root);
    const nb = data.robot.bodies.length;
    const bodies = [];
    for (let b = 0; b < nb; ++b) {
      const g = new THREE.Group();
      root.add(g);
      bodies.push(g);
    }
    const materials = new Map();
    const material = (rgba) => {
      const key = rgba.join(',');
      if (!materials.has(key)) {
        const colour = new THREE.Color(rgba[0], rgba[1], rgba[2]);
        if (ghost) colour.lerp(tint, 0.65);
        materials.set(key, new THREE.MeshLambertMaterial({color: colour, transparent: ghost, opacity: ghost ? 0.5 : rgba[3],
                                                          depthWrite: !ghost}));
      }
      return materials.get(key);
    };
    let stick = null;
    if (data.robot.visuals.length) {
      for (const v of data.robot.visuals) {
        let geometry;
        if (v.shape === 'box') geometry = new THREE.BoxGeometry(v.size[0], v.size[1], v.size[2]);
        else if (v.shape === 'sphere') geometry = new THREE.SphereGeometry(v.size[0], 12, 8);
        else geometry = new THREE.CylinderGeometry(v.size[0], v.size[0], v.size[2], 16).rotateX(Math.PI / 2);  // URDF: z axis
        const mesh = new THREE.Mesh(geometry, material(v.rgba));
        mesh.position.set(v.p[0], v.p[1], v.p[2]);
        mesh.quaternion.set(v.quat_xyzw[0], v.quat_xyzw[1], v.quat_xyzw[2], v.quat_xyzw[3]);
        bodies[v.body].add(mesh);
      }
    } else {  // no visuals: a stick figure through the body origins
      const positions = new Float32Array(6 * nb);
      const geometry = new THREE.BufferGeometry();
      geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
      stick = new THREE.LineSegments(geometry, new THREE.LineBasicMaterial({color: tint}));
      root.add(stick);
    }

    // Contacts, forces, CoM and its ground projection.
    const nc = traj.contacts.length;
    const contactMaterial = new THREE.MeshBasicMaterial({color: 0xd1495b});
    const idleMaterial = new THREE.MeshBasicMaterial({color: 0x7a8591});
    const contacts = [], arrows = [];
    for (let c = 0; c < nc; ++c) {
      const s = new THREE.Mesh(new THREE.SphereGeometry(0.014, 10, 8), idleMaterial);
      root.add(s);
      contacts.push(s);
      const arrow = new THREE.ArrowHelper(new THREE.Vector3(0, 0, 1), new THREE.Vector3(), 0.1, ghost ? tint.getHex() : 0xe76f51,
                                          0.04, 0.025);
      // Drawn over everything: a ground force points up into the foot that would otherwise hide it.
      arrow.line.material.depthTest = false;
      arrow.cone.material.depthTest = false;
      arrow.renderOrder = 10;
      root.add(arrow);
      arrows.push(arrow);
    }
    const com = new THREE.Mesh(new THREE.SphereGeometry(0.03, 16, 12),
                               new THREE.MeshLambertMaterial({color: ghost ? tint : 0xf4c542}));
    root.add(com);
    const comShadow = new THREE.Mesh(new THREE.CircleGeometry(0.03, 24), new THREE.MeshBasicMaterial({color: ghost ? tint : 0x333333}));
    root.add(comShadow);
    const dropGeometry = new THREE.BufferGeometry();
    dropGeometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(6), 3));
    const drop = new THREE.Line(dropGeometry, new THREE.LineDashedMaterial({color: 0x333333, dashSize: 0.03, gapSize: 0.02}));
    root.add(drop);

    // The CoM path over the whole trajectory.
    const path = new THREE.BufferGeometry().setFromPoints(frames.com.map((c) => new THREE.Vector3(c[0], c[1], c[2])));
    root.add(new THREE.Line(path, new THREE.LineBasicMaterial({color: ghost ? tint : 0xb08900})));

    const dir = new THREE.Vector3();
    function update(t) {
      const k = frameAt(frames, t);
      const p = frames.bodies[k];
      for (let b = 0; b < nb; ++b) {
        bodies[b].position.set(p[7 * b], p[7 * b + 1], p[7 * b + 2]);
        bodies[b].quaternion.set(p[7 * b + 3], p[7 * b + 4], p[7 * b + 5], p[7 * b + 6]);
      }
      if (stick) {
        const pos = stick.geometry.attributes.position;
        data.robot.bodies.forEach((body, b) => {
          const parent = Math.max(body.parent, 0);
          pos.setXYZ(2 * b, p[7 * parent], p[7 * parent + 1], p[7 * parent + 2]);
          pos.setXYZ(2 * b + 1, p[7 * b], p[7 * b + 1], p[7 * b + 2]);
        });
        pos.needsUpdate = true;
      }
      for (let c = 0; c < nc; ++c) {
        const cp = frames.contacts[k][c];
        const visible = cp[0] !== null;
        contacts[c].visible = visible;
        if (!visible) { arrows[c].visible = false; continue; }
        contacts[c].position.set(cp[0], cp[1], cp[2]);
        const on = frames.active ? frames.active[k][c] === 1 : false;
        contacts[c].material = on ? contactMaterial : idleMaterial;
        const f = frames.forces ? frames.forces[k][c] : null;
        const magnitude = f && f[0] !== null ? Math.hypot(f[0], f[1], f[2]) : 0;
        arrows[c].visible = magnitude > MIN_DRAWN_FORCE_N;
        if (arrows[c].visible) {
          dir.set(f[0], f[1], f[2]).normalize();
          arrows[c].position.set(cp[0], cp[1], cp[2]);
          arrows[c].setDirection(dir);
          arrows[c].setLength(magnitude * FORCE_SCALE_M_PER_N, 0.04, 0.025);
        }
      }
      const g = frames.com[k];
      com.position.set(g[0], g[1], g[2]);
      const floorZ = data.terrain.ground_height + 0.002;
      comShadow.position.set(g[0], g[1], floorZ);
      const dp = drop.geometry.attributes.position;
      dp.setXYZ(0, g[0], g[1], g[2]);
      dp.setXYZ(1, g[0], g[1], floorZ);
      dp.needsUpdate = true;
      drop.computeLineDistances();
    }
    return {root, update};
  }

  // ---------------------------------------------------------------- controls
  function buildControls(container) {
    const play = el('button', {type: 'button', id: 'play', text: 'Play'});
    const slider = el('input', {type: 'range', id: 'scrub', min: String(tMin), max: String(tMax), step: '0.001',
                                value: String(tMin)});
    const speed = el('select', {id: 'speed'});
    for (const s of SPEEDS) {
      const o = el('option', {value: String(s), text: s + '×'});
      if (s === clock.speed) o.selected = true;
      speed.append(o);
    }
    const readout = el('span', {class: 'readout', id: 'time-readout'});
    container.append(el('div', {class: 'controls'}, play, slider, el('label', {}, 'speed ', speed), readout));
    play.addEventListener('click', () => {
      clock.playing = !clock.playing;
      if (clock.playing && clock.t >= tMax) setTime(tMin);
      play.textContent = clock.playing ? 'Pause' : 'Play';
      last = null;
      if (clock.playing) requestAnimationFrame(tick);
    });
    slider.addEventListener('input', () => setTime(parseFloat(slider.value)));
    speed.addEventListener('change', () => { clock.speed = parseFloat(speed.value); });
    let last = null;
    function tick(now) {
      if (!clock.playing) return;
      if (last !== null) {
        const t = clock.t + clock.speed * (now - last) / 1000;
        if (t >= tMax) { setTime(tMax); clock.playing = false; play.textContent = 'Play'; return; }
        setTime(t);
      }
      last = now;
      requestAnimationFrame(tick);
    }
    clock.listeners.push((t) => {
      slider.value = String(t);
      readout.textContent = 't = ' + t.toFixed(3) + ' s · ' + trajs.map((tr) => tr.label + ': ' + phaseAt(tr, t)).join(' · ');
    });
  }

  function buildLegend(container) {
    const legend = el('div', {class: 'legend'});
    legend.append(el('h2', {text: 'In the replay'}));
    trajs.forEach((t, i) => {
      const box = el('input', {type: 'checkbox', checked: ''});
      box.addEventListener('change', () => { scene3d.robotObjects[i].visible = box.checked; scene3d.render(); });
      legend.append(el('div', {}, el('label', {}, box, el('span', {class: 'swatch', style: 'background:' +
        TRAJ_COLOURS[i % TRAJ_COLOURS.length]}), t.label + (i === 0 ? ' (solid)' : ' (ghost)'))));
    });
    legend.append(el('div', {text: 'Red dots: contact points in contact (grey: not). Orange arrows: contact forces (' +
      (1 / FORCE_SCALE_M_PER_N / 1000).toFixed(2) + ' kN per metre). Yellow ball: CoM, with its ground projection and its path.'}));
    legend.append(el('div', {text: 'Drag to orbit, wheel to zoom, right-drag to pan.'}));
    container.append(legend);
  }

  // ---------------------------------------------------------------- plots
  const charts = [];
  const timeCharts = [];
  const cursorPlugin = {
    id: 'aakdTime',
    beforeDatasetsDraw(chart, args, opts) {
      if (!opts.phases) return;
      const {ctx, chartArea, scales} = chart;
      ctx.save();
      opts.phases.forEach((p, i) => {
        const x0 = scales.x.getPixelForValue(p.t0), x1 = scales.x.getPixelForValue(p.t1);
        ctx.fillStyle = PHASE_COLOURS[i % PHASE_COLOURS.length];
        ctx.fillRect(x0, chartArea.top, x1 - x0, chartArea.bottom - chartArea.top);
      });
      ctx.restore();
    },
    afterDatasetsDraw(chart, args, opts) {
      if (!opts.cursor) return;
      const {ctx, chartArea, scales} = chart;
      const x = scales.x.getPixelForValue(clock.t);
      ctx.save();
      ctx.strokeStyle = 'rgba(0,0,0,0.55)';
      ctx.lineWidth = 1;
      ctx.beginPath();
      ctx.moveTo(x, chartArea.top);
      ctx.lineTo(x, chartArea.bottom);
      ctx.stroke();
      ctx.restore();
    },
  };
  Chart.register(cursorPlugin);
  Chart.defaults.animation = false;
  Chart.defaults.font.size = 10;
  Chart.defaults.elements.point.radius = 0;
  Chart.defaults.elements.line.borderWidth = 1.4;
  Chart.defaults.plugins.legend.labels.boxWidth = 10;

  const xy = (xs, ys) => {
    const out = [];
    for (let i = 0; i < xs.length; ++i) out.push({x: xs[i], y: ys[i]});
    return out;
  };
  function plotBox(grid) {
    const box = el('div', {class: 'plot'});
    grid.append(box);
    return box;
  }
  function emptyPlot(grid, title, why) {
    const box = plotBox(grid);
    box.append(el('div', {class: 'empty', text: title + ': ' + why}));
  }
  function timeChart(grid, title, yLabel, datasets, legend = true) {
    const box = plotBox(grid);
    const canvas = el('canvas', {});
    box.append(canvas);
    const chart = new Chart(canvas, {
      type: 'line',
      data: {datasets},
      options: {
        parsing: false, normalized: true, maintainAspectRatio: false, spanGaps: false,
        scales: {x: {type: 'linear', min: tMin, max: tMax, title: {display: true, text: 't (s)'}},
                 y: {title: {display: true, text: yLabel}}},
        plugins: {title: {display: true, text: title}, aakdTime: {phases: main.phase_spans, cursor: true},
                  tooltip: {enabled: false}, legend: {display: legend, labels: {filter: (item) => item.text !== ''}}},
      },
    });
    charts.push(chart);
    timeCharts.push(chart);
    return chart;
  }
  const dash = [5, 3];
  const trajColour = (i) => TRAJ_COLOURS[i % TRAJ_COLOURS.length];

  function trajectoryKey() {  // the joint plots have no legend of their own
    const key = el('div', {class: 'key'});
    trajs.forEach((t, i) => key.append(el('span', {class: 'swatch', style: 'background:' + trajColour(i)}), t.label + '   '));
    key.append(el('span', {class: 'swatch', style: 'background:#555'}), 'envelope at the open-circuit voltage   ');
    key.append(el('span', {class: 'swatch', style: 'background:#b3261e'}), 'at the lowest bus voltage (torque-speed plane)');
    key.append(el('span', {text: '   · shaded bands: phases of ' + main.label + ' (' +
      main.phase_spans.map((p) => p.name).join(', ') + ')'}));
    return key;
  }

  function buildPlots(container) {
    const joints = data.robot.joints;
    const multi = trajs.length > 1;

    container.append(el('h2', {text: 'Joint torques and the actuator envelope (dashed: the admissible torque at the ' +
      'sample\'s speed and bus voltage)'}));
    container.append(trajectoryKey());
    const torqueGrid = el('div', {class: 'grid joints'});
    container.append(torqueGrid);
    joints.forEach((joint, j) => {
      const ds = [];
      trajs.forEach((t, i) => {
        const s = t.series;
        if (s.tau) ds.push({label: multi ? t.label : 'τ', data: xy(s.t, s.tau[j]), borderColor: trajColour(i)});
        if (s.tau_max && i === 0) {
          ds.push({label: 'envelope', data: xy(s.t, s.tau_max[j]), borderColor: '#555', borderDash: dash, borderWidth: 1});
          ds.push({label: '', data: xy(s.t, s.tau_min[j]), borderColor: '#555', borderDash: dash, borderWidth: 1});
        }
      });
      if (!ds.length) { emptyPlot(torqueGrid, joint, 'no torque channel'); return; }
      timeChart(torqueGrid, joint, 'τ (N·m)', ds, false);
    });

    container.append(el('h2', {text: 'Torque-speed plane per joint (lines: envelope at the open-circuit and the lowest ' +
      'bus voltage; dot: the replay time)'}));
    container.append(trajectoryKey());
    const planeGrid = el('div', {class: 'grid joints'});
    container.append(planeGrid);
    joints.forEach((joint, j) => {
      const ds = [];
      const env = main.envelopes[j];
      if (env) {
        env.curves.forEach((c, ci) => {
          const colour = ci === 0 ? '#555' : '#b3261e';
          ds.push({label: fmt(c.bus_voltage_V, 1) + ' V', data: xy(c.speed, c.max), borderColor: colour, borderDash: ci ? dash : []});
          ds.push({label: '', data: xy(c.speed, c.min), borderColor: colour, borderDash: ci ? dash : []});
        });
      }
      const markers = [];
      trajs.forEach((t, i) => {
        const s = t.series;
        if (!s.tau || !s.qd) return;
        ds.push({label: t.label, data: xy(s.qd[j], s.tau[j]), borderColor: trajColour(i), showLine: false, pointRadius: 1.3,
                 pointBackgroundColor: trajColour(i), pointBorderWidth: 0});
        const marker = {label: '', data: [{x: s.qd[j][0], y: s.tau[j][0]}], borderColor: '#000', showLine: false,
                        pointRadius: 4, pointBackgroundColor: trajColour(i)};
        ds.push(marker);
        markers.push({marker, s});
      });
      if (!ds.length) { emptyPlot(planeGrid, joint, 'no speed or torque channel'); return; }
      const box = plotBox(planeGrid);
      const canvas = el('canvas', {});
      box.append(canvas);
      const chart = new Chart(canvas, {
        type: 'line', data: {datasets: ds},
        options: {parsing: false, maintainAspectRatio: false,
                  scales: {x: {type: 'linear', title: {display: true, text: 'q̇ (rad/s)'}},
                           y: {title: {display: true, text: 'τ (N·m)'}}},
                  plugins: {title: {display: true, text: joint}, tooltip: {enabled: false}, legend: {display: false}}},
      });
      charts.push(chart);
      clock.listeners.push((t) => {
        for (const {marker, s} of markers) {
          const k = frameAt({t: s.t}, t);
          marker.data[0] = {x: s.qd[j][k], y: s.tau[j][k]};
        }
        chart.update('none');
      });
    });

    container.append(el('h2', {text: 'Whole body'}));
    const wide = el('div', {class: 'grid wide'});
    container.append(wide);
    const axes = ['x', 'y', 'z'];
    const perAxis = (get, names, title, unit) => {
      const ds = [];
      trajs.forEach((t, i) => {
        const series = get(t.series);
        if (!series) return;
        series.forEach((ys, a) => ds.push({label: names[a] + (multi ? ' ' + t.label : ''), data: xy(t.series.t, ys),
                                           borderColor: AXIS_COLOURS[a % 3], borderDash: i ? dash : []}));
      });
      if (!ds.length) { emptyPlot(wide, title, 'not in these trajectories'); return; }
      timeChart(wide, title, unit, ds);
    };
    perAxis((s) => s.com, axes, 'CoM position (world)', 'm');
    perAxis((s) => [s.orientation.roll, s.orientation.pitch, s.orientation.yaw], ['roll', 'pitch', 'yaw'],
            'Base orientation (unwrapped axis angles; exact for a single-axis turn)', 'rad');
    perAxis((s) => s.k_G, ['k_x', 'k_y', 'k_z'], 'Centroidal angular momentum (about the CoM, world axes)', 'N·m·s');
    const contactSeries = (key, title, unit, scale) => {
      const ds = [];
      trajs.forEach((t, i) => {
        const series = t.series[key];
        if (!series) return;
        series.forEach((ys, c) => ds.push({label: t.contacts[c] + (multi ? ' ' + t.label : ''),
                                           data: xy(t.series.t, ys.map((y) => y === null ? null : y * scale)),
                                           borderColor: CONTACT_COLOURS[c % CONTACT_COLOURS.length], borderDash: i ? dash : []}));
      });
      if (!ds.length) { emptyPlot(wide, title, 'no contact forces in these trajectories'); return; }
      timeChart(wide, title, unit, ds);
    };
    contactSeries('normal_force', 'Contact normal forces', 'N', 1);
    contactSeries('cone_usage', 'Friction-cone usage |f_t| / (μ f_n) (100 % = slipping)', '%', 100);
    const bus = [];
    trajs.forEach((t, i) => {
      if (t.series.bus_voltage) {
        bus.push({label: t.label + ' (' + t.series.bus_voltage_source + ')', data: xy(t.series.t, t.series.bus_voltage),
                  borderColor: trajColour(i)});
      }
    });
    if (bus.length) timeChart(wide, 'Bus voltage', 'V', bus); else emptyPlot(wide, 'Bus voltage', 'not logged and not estimable');

    let pending = false;  // redraw the time cursors at most once per animation frame
    clock.listeners.push(() => {
      if (pending) return;
      pending = true;
      requestAnimationFrame(() => { pending = false; timeCharts.forEach((c) => c.draw()); });
    });
  }

  function buildFooter() {
    const footer = el('footer', {});
    footer.append(el('div', {text: 'Generated by ' + data.generator + ' · robot model ' + data.robot.source}));
    footer.append(el('div', {text: 'Inlined libraries: ' + data.libraries.map((l) => l.name + ' (Debian ' + l.package + ' ' +
      l.version + ', ' + l.license + ')').join('; ')}));
    footer.append(el('div', {text: 'Files: ' + trajs.map((t) => t.file).join(', ')}));
    document.body.append(footer);
  }

  // ---------------------------------------------------------------- assemble
  try {
    buildHeader();
    const body = el('main', {});
    document.body.insertBefore(body, statusEl.nextSibling);
    body.append(el('h2', {text: 'Replay'}));
    const replay = el('div', {class: 'replay'});
    const left = el('div', {}), right = el('div', {});
    replay.append(left, right);
    body.append(replay);
    buildScene(left);
    buildControls(left);
    buildLegend(right);
    const plots = el('div', {});
    body.append(plots);
    buildPlots(plots);
    buildFooter();

    // #t=SECONDS opens the replay at that time (the browser test scrubs to mid-flight this way).
    const hashTime = /(?:^#|&)t=([-0-9.e]+)/.exec(window.location.hash);
    setTime(hashTime ? parseFloat(hashTime[1]) : tMin);
    timeCharts.forEach((c) => c.draw());
    const pixels = scene3d.robotPixels();
    statusEl.dataset.charts = String(charts.length);
    statusEl.dataset.scenePixels = String(pixels);
    statusEl.dataset.time = clock.t.toFixed(4);
    statusEl.dataset.errors = String(errors.length);
    if (pixels === 0) { fail('the 3D scene drew no robot'); return; }
    statusEl.dataset.state = errors.length ? 'error' : 'ready';
    statusEl.textContent = errors.length ? 'drawn with ' + errors.length + ' errors: ' + errors.join('; ')
                                         : 'ready · ' + charts.length + ' plots';
  } catch (e) {
    errors.push(String(e && e.message));
    fail(e && e.message ? e.message : String(e));
  }
})();
