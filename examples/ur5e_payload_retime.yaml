# A fast transfer on the UR5e carrying a 4 kg part: the durations as written exceed the
# velocity, acceleration, jerk and joint torque limits, and `retime: on` stretches each run by the
# least factor that satisfies them all (see the notes trajc prints). Without it, trajc refuses
# and names the least duration that would work.
robot: ../robots/ur5e.urdf
controller: {rate: 500}
limits: {acceleration: 6, jerk: 60}
payload: {mass: 4.0, com: [0, 0, 0.06], inertia: {ixx: 0.01, iyy: 0.01, izz: 0.008}}
retime: on
defaults: {scheme: quintic}   # C² everywhere: with a jerk limit, acceleration must not step
start: {joints: [0deg, -90deg, 90deg, -90deg, -90deg, 0deg]}
waypoints:
  - {name: above_bin, joints: [-70deg, -60deg, 80deg, -110deg, -90deg, -70deg], duration: 0.6}
  - {name: grasp, joints: [-70deg, -48deg, 84deg, -126deg, -90deg, -70deg], duration: 0.3}
  - {name: lift, joints: [-70deg, -60deg, 80deg, -110deg, -90deg, -70deg], duration: 0.3}
  - {name: swing, joints: [50deg, -75deg, 100deg, -115deg, -90deg, 50deg], duration: 0.8}
  - {name: above_fixture, joints: [90deg, -65deg, 95deg, -120deg, -90deg, 90deg], duration: 0.4}
  - {name: home, joints: [0deg, -90deg, 90deg, -90deg, -90deg, 0deg], duration: 0.8}
