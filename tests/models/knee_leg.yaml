closed_loop: [['crank_tip', 'rod_top']]
type: ['6d']
name_mot: ['hip', 'knee_m']
