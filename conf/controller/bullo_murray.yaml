name: bullo_murray
law: bullo_murray
u_max: 1e6
