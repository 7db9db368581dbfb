forgatÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿºÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿµe_probabilitydometry: wheels
platform: {preset: rectangle, half_length: 0.3}
initÔal_ppixel_vaose: [0ÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿ.5, 2.5, 0]
sensor88888888888steer_encoder_perma9999999999999999999999999999999999999999999999ÐÐÐÐÐÀÐÐy) :[w˜šš“Œ‹š‘es: 
ÐÐÐÐÐÐÐÐÐÐÐÐÐÐÐÐÐ9999999999999999t_version: 1
odometry: wheels
platform: {preset: rectangle, half_length: 0.3}
initiÐÐy) :variance_haading_per_m[w˜šš“Œ‹šÿcs: 
ÐÐÐÐÐÐÐÐÐÐÐÐÐÐÐÐÐ99999ÿÿÿÿÿÿÿÿÿ99999999999999999999999999999999999999999ÐÐÐÐÐÐÐÐy) :[w˜šš“Œ‹š‘es: 
ÐÐÐÐÐÐÐÐÐÐÐˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆm: {preset: rectangle, half_length: 0.3}
initial_poss|eer_encoder_pee: [0.5, 2.5, 0]
sensors: [odometry, landmark_sensorgyÿÿ_@Ø½r/]
sterey:
  mount: [0.3' 0, 0]
  baseline: 0.ÿÿÿÿÿÿÿÿÿÿÿÿextra5, 2.5, 0]
sensor8888888888888888888888888forma9999999999999999999999999999999999999999999999ÐÐÐÐÐÐÐÐy) :[w˜šš“Œ‹š‘es: 
ÐÐÐÐÐÐÐÐÐÐÐÐÐÐÐÐÐ9999999999ˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆm: {preset: rectangle, half_length: 0.3}
initial_poss|eer_encoder_pee: [0.5, 2.5, 0]
sensors: [odometry, landmark_sensorgyr/]
sterey:
  mount: [0.3' 0, 0]
  baseline: 0.12
  999999999999ÖÖÖÖÖÖÖÖ9