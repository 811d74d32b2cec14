# A straight weld seam at constant speed: one Cartesian lspb segment whose tool accelerates at
# 0.5 m/s² to 20 mm/s, holds that speed along the 0.3 m seam and stops. The torch (TCP) is
# 200 mm out from the flange and tilted 15° back along the seam.
robot: ../robots/ur5e.urdf
tool: {link: flange, offset: {xyz: [0, 0, 200mm], rpy: [0, 0, 0]}}
station: {pose: {xyz: [0.35, -0.15, 0.05], rpy: [0, 0, 90deg]}}
start: {joints: [0, -90deg, 90deg, -90deg, -90deg, 0]}
controller: {rate: 500}
waypoints:
  - name: seam_start
    pose: {xyz: [0, 0, 0.02], rpy: [180deg, 15deg, 0]}
    duration: 2.0
    scheme: quintic
  - name: seam_end
    pose: {xyz: [0.3, 0, 0.02], rpy: [180deg, 15deg, 0]}
    duration: 15.06  # 0.3 m at 20 mm/s plus one blend: 0.04 s at 0.5 m/s², plus its 0.02 s jerk phase
    space: cartesian
    scheme: lspb
    blend: {acceleration: 0.5}
  - name: clear
    pose: {xyz: [0.3, 0, 0.15], rpy: [180deg, 15deg, 0]}
    duration: 1.0
    space: cartesian
    scheme: quintic
