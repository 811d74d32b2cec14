# expect: 5:20: error: the program runs from t=0 to 2 s but the station profile covers t=0.5–2.5 s; extend the profile, or shift it with the station's 'time'
# schema: valid
robot: ../../robots/ur5e.urdf
tool: {link: flange, offset: {xyz: [0, 0, 150mm], rpy: [0, 0, 0]}}
station: {profile: profiles/short.csv, time: 0.5}
start: {joints: [0, -150deg, 70deg, -10deg, -90deg, 0]}
waypoints:
  - name: above
    pose: {xyz: [0, 0, 0.1], rpy: [180deg, 0, 90deg]}
    duration: 2
