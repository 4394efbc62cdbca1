robots: [[0, 0, 0], [-4, 2, 0], [-8, 2, 0]]   # initial (x, y, theta); robots[0] is the reference
formation: [{L: 1.0, psi: 1.5707963267948966}] # one link per follower, robots 2..n
reference: [{until: 20, v: [0.3, 0.0]}, {until: 40, v: [0.0, 0.3]}, {v: [0.3, 0.0]}]
law: {name: coupled, q: 5.0, k: 1.0}           # baseline {k} | coupled {q, k} | adaptive {kd, k}
reading: delayed                               # delayed | exact
limits: {v_max: 1.0}
time: {dt: 0.01, duration: 80.0}
metrics: {threshold: 0.05}
record: {every: 1}                             # trajectory row every N steps; 0 = none
